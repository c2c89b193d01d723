#!/usr/bin/env bash
# Starts gearrattle-server from IMAGE as the container NAME, its gRPC port published on
# 127.0.0.1:PORT, and waits until it answers SERVING (the image's own health command, run
# inside the container, as its HEALTHCHECK does).
#
#   bash examples/ci/start-server.sh IMAGE NAME PORT
#
# CONTAINER_ENGINE: docker (default) or podman. GEARRATTLE_CI_RUN_OPTIONS: more options
# for `run` (the container tests label their containers with it).
set -euo pipefail
if [ $# -ne 3 ]; then
  echo "usage: $0 IMAGE NAME PORT" >&2
  exit 2
fi
engine=${CONTAINER_ENGINE:-docker}
image=$1 name=$2 port=$3

# shellcheck disable=SC2086  # the extra options, word by word
"$engine" run -d --name "$name" ${GEARRATTLE_CI_RUN_OPTIONS:-} \
  -p "127.0.0.1:$port:50051" "$image" >/dev/null
for _ in $(seq 1 60); do
  if "$engine" exec "$name" gearrattle --server 127.0.0.1:50051 --timeout 2 health \
      >/dev/null 2>&1; then
    echo "gearrattle-server ($image) is SERVING on 127.0.0.1:$port"
    exit 0
  fi
  sleep 1
done
echo "gearrattle-server did not answer SERVING within 60 s; its log:" >&2
"$engine" logs "$name" >&2 || true
exit 1
