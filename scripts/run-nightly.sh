#!/usr/bin/env bash
# The checks that are too slow for every landing, run on their own (docs/operations.md,
# "CI and its phases"). Each is a stronger form of a check .ci/run makes on every landing:
#
#   1. the server image built from source, as a user's `docker build` does it
#      (docker/Dockerfile's build stage: install-deps.sh and run-tests.sh in a clean
#      Debian 12, a second full compile), then every container check against that image;
#      .ci/run builds the image from the release tree it has just tested instead;
#   2. clang-tidy over every file, without the cache of files that passed before;
#   3. the fuzzers for SECONDS each (default 600; CI fuzzes 20 s each).
#
# Usage: scripts/run-nightly.sh [SECONDS]. Needs root, as the container tests do.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}

phase_table_file=out/nightly-phases.txt
# shellcheck source=lib/phase-table.sh
source scripts/lib/phase-table.sh

phase "server image from source + container checks" \
  env GEARRATTLE_IMAGE_BUILD=source bash scripts/run-container-tests.sh
phase "static checks without the cache" env GEARRATTLE_TIDY_CACHE=off bash scripts/run-static-checks.sh
phase "fuzzers, $seconds s each" bash scripts/run-fuzzers.sh "$seconds"
