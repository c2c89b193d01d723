#!/usr/bin/env bash
# The containers of docker/, built and run for real with podman (no Docker engine, no
# image registry needed), then checked by tests/container (pytest):
#
#   1. installs podman, runc, debootstrap, podman-compose and what they need, and
#      writes podman's settings for these machines (scripts/lib/podman-setup.sh);
#   2. builds the host binaries if needed (the reference server and the CLI);
#   3. makes the Debian 12 base image from Debian's packages, once per machine
#      (scripts/lib/debian-base-image.sh);
#   4. builds the server image with docker/Dockerfile, its runtime stage taking the
#      binaries of the release tree of step 2 (GEARRATTLE_IMAGE_BUILD=source: the
#      Dockerfile's own from-source build instead), and the Redis and balancer images of
#      docker/compose.yaml (--pull=never: FROM finds the local base);
#   5. installs the npm packages of examples/node and tests/container/k8s;
#   6. runs tests/container: one server container, the Compose stack, the Kubernetes
#      manifests against the image, the Node.js client;
#   7. removes every container, network and volume the run created, also when a check
#      fails or the run is interrupted. Images stay: they are the next run's cache.
#
# Needs root (rootful podman, debootstrap), as CI runs. Heavy steps run under nice.
# Extra arguments go to pytest (e.g. -k single). Measured figures are printed at the
# end and kept in out/container-tests/figures.json.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"

if [ "$(id -u)" -ne 0 ]; then
  echo "container-tests: needs root (rootful podman and debootstrap), as CI runs it" >&2
  exit 2
fi

# shellcheck source=lib/podman-setup.sh
source scripts/lib/podman-setup.sh
# shellcheck source=lib/debian-base-image.sh
source scripts/lib/debian-base-image.sh

started=$(date +%s)
phase() { echo "container-tests: [$(($(date +%s) - started)) s] $*"; }

# Unique to this run: every container, network and volume it makes carries it (names
# and labels), so that the clean-up removes only those.
prefix="grct-$(date +%s)-$$"
label=org.gearrattle.container-tests
out_dir="$repo/out/container-tests"
mkdir -p "$out_dir"

# A long step runs in the background and is waited for: a non-interactive bash does not
# act on Ctrl-C while a foreground program that handles SIGINT itself (podman) runs, so
# the run would go on to the next step; `wait` returns at once and the trap runs.
step_pid=""
interruptible() {
  "$@" &
  step_pid=$!
  local status=0
  wait "$step_pid" || status=$?
  step_pid=""
  return "$status"
}

# An interrupted podman build leaves its working containers (buildah's, named
# ...-working-container, not listed by `podman ps`) behind, even with --force-rm: the ones
# created since this run started are its own.
run_started=$(date +%s)
remove_build_leftovers() {
  local id created
  while read -r id created; do
    [ -n "$id" ] || continue
    if [ "$(date -d "$created" +%s 2>/dev/null || echo 0)" -ge "$run_started" ]; then
      podman rm -f "$id" >/dev/null 2>&1 || true
    fi
  done < <(podman ps -a --external --filter name=working-container \
             --format '{{.ID}} {{.CreatedAt}}' 2>/dev/null | sed 's/ UTC$//')
}

cleanup() {
  local status=$? filter ids
  if [ -n "$step_pid" ]; then
    kill "$step_pid" 2>/dev/null || true
    wait "$step_pid" 2>/dev/null || true
    remove_build_leftovers
  fi
  for filter in "label=$label=$prefix" "label=io.podman.compose.project=$prefix"; do
    ids=$(podman ps -aq --filter "$filter" 2>/dev/null || true)
    # shellcheck disable=SC2086  # one id per word
    [ -z "$ids" ] || podman rm -f -v -t 5 $ids >/dev/null 2>&1 || true
    ids=$(podman network ls -q --filter "$filter" 2>/dev/null || true)
    # shellcheck disable=SC2086
    [ -z "$ids" ] || podman network rm -f $ids >/dev/null 2>&1 || true
    ids=$(podman volume ls -q --filter "$filter" 2>/dev/null || true)
    # shellcheck disable=SC2086
    [ -z "$ids" ] || podman volume rm -f $ids >/dev/null 2>&1 || true
  done
  local left
  left=$(podman ps -aq --filter "label=$label=$prefix" 2>/dev/null || true)
  left+=$(podman ps -aq --filter "label=io.podman.compose.project=$prefix" 2>/dev/null || true)
  if [ -n "$left" ]; then
    echo "container-tests: could not remove containers: $left" >&2
    [ "$status" -ne 0 ] || status=1
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

phase "installing container tools"
install_container_packages
configure_podman

phase "host build (the reference server and the CLI)"
bash scripts/install-deps.sh
cmake --preset release >/dev/null
interruptible nice -n 15 cmake --build --preset release >"$out_dir/host-build.log" 2>&1 || {
  tail -n 40 "$out_dir/host-build.log" >&2
  echo "container-tests: the host build failed" >&2
  exit 1
}

phase "base image"
ensure_debian_base_image

# --format docker: the OCI image format has no HEALTHCHECK, and podman drops it there.
# --force-rm: a failed build removes its working containers too (an interrupted one
# does not: remove_build_leftovers above).
build_image() {
  local image=$1 log="$out_dir/build-$1.log"
  shift
  local begun
  begun=$(date +%s)
  if ! interruptible nice -n 15 podman build --pull=never --format docker --layers \
      --force-rm -t "$image:latest" "$@" >"$log" 2>&1; then
    tail -n 60 "$log" >&2
    echo "container-tests: building $image failed (log: $log)" >&2
    exit 1
  fi
  phase "built $image in $(($(date +%s) - begun)) s," \
    "$(podman image inspect --format '{{.Size}}' "$image:latest" | awk '{printf "%.1f MB", $1 / 1e6}')"
}

# The server image takes the binaries of the release tree built above, the ones the test
# suite has just passed: a build context named `build` stands in for the Dockerfile's
# build stage (podman and BuildKit let a named context replace a stage of that name), so
# only the runtime stage runs, unchanged, with its library check. The Dockerfile's own
# from-source build (what a user's `docker build` does: install-deps.sh and run-tests.sh
# in a clean Debian 12, a second full compile) runs with GEARRATTLE_IMAGE_BUILD=source.
image_source=${GEARRATTLE_IMAGE_BUILD:-release-tree}
server_image_args=(-f docker/Dockerfile)
case "$image_source" in
  release-tree)
    binaries="$out_dir/release-tree"
    rm -rf "$binaries"
    mkdir -p "$binaries/src/build/release/bin"
    cp build/release/bin/gearrattle-server build/release/bin/gearrattle \
      "$binaries/src/build/release/bin/"
    server_image_args+=(--build-context "build=$binaries")
    ;;
  source) ;;
  *) echo "container-tests: GEARRATTLE_IMAGE_BUILD is release-tree or source, not '$image_source'" >&2
     exit 2 ;;
esac

phase "images (server from the $image_source)"
build_image gearrattle-server "${server_image_args[@]}" .
build_image gearrattle-redis docker/redis
build_image gearrattle-balancer docker/balancer

phase "npm packages"
for package in examples/node tests/container/k8s; do
  (cd "$package" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
done

phase "checks"
figures="$out_dir/figures.json"
rm -f "$figures"
set +e
GEARRATTLE_CT_PREFIX=$prefix GEARRATTLE_CT_FIGURES=$figures \
  GEARRATTLE_SERVER_IMAGE=localhost/gearrattle-server:latest \
  GEARRATTLE_CLI_BIN="$repo/build/release/bin/gearrattle" \
  GEARRATTLE_SERVER_BIN="$repo/build/release/bin/gearrattle-server" \
  PYTHONDONTWRITEBYTECODE=1 \
  timeout --foreground 1800 /usr/bin/python3 -m pytest -p no:cacheprovider -v -rs tests/container "$@"
result=$?
set -e
if [ -f "$figures" ]; then
  phase "measured:"
  cat "$figures"
fi
phase "done (pytest exit $result)"
exit "$result"
