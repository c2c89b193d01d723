#!/usr/bin/env bash
# clang-tidy over every source of core/ and server/ with the checks listed (and
# explained) in .clang-tidy; any finding fails. Needs the compile database of the
# release build (configured here if missing). Extra arguments go to run-clang-tidy
# (e.g. a regex of files: scripts/run-static-checks.sh core/src/model.cc).
set -euo pipefail
cd "$(dirname "$0")/.."

[ -f build/release/compile_commands.json ] || cmake --preset release >/dev/null
# The generated protobuf headers must exist before their includers can be parsed.
cmake --build build/release --target gearrattle_proto >/dev/null

files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  files=("$PWD/core/src/" "$PWD/server/")
fi
started=$SECONDS
run-clang-tidy-14 -quiet -p build/release -j "$(nproc)" "${files[@]}" \
  >build/release/clang-tidy.log 2>&1 || {
  grep -E "(warning|error):" build/release/clang-tidy.log | sort -u
  echo "static checks: findings above (full log: build/release/clang-tidy.log)"
  exit 1
}
echo "static checks: clang-tidy clean over core/ and server/ ($(( SECONDS - started )) s)"
