#!/usr/bin/env bash
# The paper's figures 4-14 and thresholds, and the figures of docs/dynamics.md, drawn
# from the running service.
#
#   1. installs missing Debian packages and builds gearrattle-server and the Python stubs
#      if needed (CMake preset "release"; builds take the shared build lock);
#   2. starts gearrattle-server on 127.0.0.1 (a port the kernel picks) with an SQLite
#      cache in OUT/cache.sqlite, unless --address HOST:PORT (or $GEARRATTLE_SERVER) names
#      a server that is already running;
#   3. runs `python3 -m gearrattle.reproduce --address ... --out OUT`: PNG figures and the
#      CSV data behind each under OUT/figures/, the six paper cases and the thresholds on
#      stdout; then `python3 -m gearrattle.dynamics_figures --out OUT/dynamics` (the
#      frequency response with its folds, bifurcation diagrams, a basin; about 25 s) and
#      `python3 -m gearrattle.mesh_figures --out OUT/mesh` (docs/mesh-stiffness.md: the
#      stiffness wave, the parametric tongues, the thresholds with the wave; ~10 s) and
#      `python3 -m gearrattle.rattle_figures --out OUT/rattle` (a loose gear under three
#      harmonics, a rattle map, the example gearbox; about 40 s);
#   4. stops the server it started, whatever happens.
#
# usage: scripts/reproduce-paper.sh [--address HOST:PORT] [--out DIR (default <repo>/out)]
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir="$repo/build/release"
out_dir="$repo/out"
address=${GEARRATTLE_SERVER:-}
lock=${GEARRATTLE_BUILD_LOCK:-/tmp/gearrattle-build.lock}
while [ $# -gt 0 ]; do
  case "$1" in
    --address) address=$2; shift 2 ;;
    --out) out_dir=$2; shift 2 ;;
    -h | --help) sed -n '2,18p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "reproduce-paper: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
mkdir -p "$out_dir"

locked() {
  if command -v flock >/dev/null 2>&1; then flock "$lock" "$@"; else "$@"; fi
}

# Debian's interpreter: it has python3-grpcio, -numpy and -matplotlib (a pyenv may not).
python=/usr/bin/python3
[ -x "$python" ] || python=$(command -v python3)

# --- 1. packages and build -------------------------------------------------------------
cd "$repo"
bash "$repo/scripts/install-deps.sh"
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  locked cmake --preset release
fi
locked cmake --build --preset release --target gearrattle-server python_stubs

# --- 2. server (unless one was named) ------------------------------------------------
# shellcheck source=lib/server.sh
source "$repo/scripts/lib/server.sh"
if [ -z "$address" ]; then
  start_gearrattle_server reproduce-paper "$build_dir/bin/gearrattle-server" \
    "$out_dir/server.log" --listen 127.0.0.1:0 --cache "sqlite:$out_dir/cache.sqlite"
  address=$server_address
  echo "reproduce-paper: started gearrattle-server on $address (log $out_dir/server.log)" >&2
fi

# --- 3. the figures ------------------------------------------------------------------
PYTHONPATH="$build_dir/python:$repo/client/python${PYTHONPATH:+:$PYTHONPATH}" MPLBACKEND=Agg \
  "$python" -m gearrattle.reproduce --address "$address" --out "$out_dir"
PYTHONPATH="$build_dir/python:$repo/client/python${PYTHONPATH:+:$PYTHONPATH}" MPLBACKEND=Agg \
  "$python" -m gearrattle.dynamics_figures --address "$address" --out "$out_dir/dynamics"
PYTHONPATH="$build_dir/python:$repo/client/python${PYTHONPATH:+:$PYTHONPATH}" MPLBACKEND=Agg \
  "$python" -m gearrattle.rattle_figures --address "$address" --out "$out_dir/rattle" \
  --gearbox "$repo/examples/gearbox/idle_5speed.json"
PYTHONPATH="$build_dir/python:$repo/client/python${PYTHONPATH:+:$PYTHONPATH}" MPLBACKEND=Agg \
  "$python" -m gearrattle.mesh_figures --address "$address" --out "$out_dir/mesh"
