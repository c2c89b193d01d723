#!/usr/bin/env bash
# Builds the libFuzzer targets (preset fuzz: clang, ASan + UBSan) and runs each for
# SECONDS (default 20, what CI runs) from the committed seeds in tests/fuzz/corpus/.
# Inputs found along the way stay in build/fuzz/tests/fuzz/work/ (a later run starts
# from them too); a crash, hang or leak is written to build/fuzz/tests/fuzz/artifacts/
# and fails the run. Longer runs, e.g. ten minutes each:
#   scripts/run-fuzzers.sh 600
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-20}
cmake --preset fuzz -DGEARRATTLE_FUZZ_SECONDS="$seconds" >/dev/null
cmake --build --preset fuzz
# Each test's own timeout is 300 s; longer runs need a longer one.
ctest --preset fuzz -j "$(nproc)" --timeout $(( seconds + 300 ))
