#!/usr/bin/env bash
# Prints the server container's log (for the job's record) and removes it.
#
#   bash examples/ci/stop-server.sh NAME
set -euo pipefail
if [ $# -ne 1 ]; then
  echo "usage: $0 NAME" >&2
  exit 2
fi
engine=${CONTAINER_ENGINE:-docker}
"$engine" logs "$1" 2>&1 | tail -n 50 || true
"$engine" stop -t 20 "$1" >/dev/null && "$engine" rm "$1" >/dev/null
