#!/usr/bin/env bash
# clang-tidy over every source of core/ and server/ with the checks listed (and
# explained) in .clang-tidy; any finding fails. Needs the compile database of the
# release build (configured here if missing). A file that passed before on this machine
# with the same content, includes and compile flags is not analysed again
# (scripts/lib/clang_tidy_cached.py says what the key covers); GEARRATTLE_TIDY_CACHE=off
# analyses every file. Extra arguments are regular expressions over the files to check
# (e.g. scripts/run-static-checks.sh core/src/model.cc).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh >/dev/null
[ -f build/release/compile_commands.json ] || cmake --preset release >/dev/null
# The generated protobuf headers must exist before their includers can be parsed.
cmake --build build/release --target gearrattle_proto >/dev/null

patterns=("$@")
if [ ${#patterns[@]} -eq 0 ]; then
  patterns=("^$PWD/core/src/" "^$PWD/server/")
fi
cache_flags=()
[ "${GEARRATTLE_TIDY_CACHE:-on}" = off ] && cache_flags=(--no-cache)
exec /usr/bin/python3 scripts/lib/clang_tidy_cached.py --build-dir build/release \
  --source-root "$PWD" --jobs "$(nproc)" --log build/release/clang-tidy.log \
  "${cache_flags[@]}" "${patterns[@]}"
