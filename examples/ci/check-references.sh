#!/usr/bin/env bash
# Re-runs every pinned reference of REFERENCES (a directory of `gearrattle pin` files)
# with `gearrattle check` against the server on 127.0.0.1:PORT, and writes one JUnit
# report per file into REPORTS (REPORTS/<file>.xml). The CLI is the one in IMAGE, so the
# client is the same build as the server and the job needs nothing but the image.
#
#   bash examples/ci/check-references.sh IMAGE PORT REFERENCES REPORTS
#
# Every file is checked, whatever the others gave; the exit code is check's own for the
# worst of them: 5 (a report could not be written), 2 (an unusable reference), 3 (a case
# could not run), 4 (a mismatch), else 0. CONTAINER_ENGINE: docker (default) or podman.
set -euo pipefail
if [ $# -ne 4 ]; then
  echo "usage: $0 IMAGE PORT REFERENCES REPORTS" >&2
  exit 2
fi
engine=${CONTAINER_ENGINE:-docker}
image=$1 port=$2
references=$(cd "$3" && pwd)
mkdir -p "$4"
reports=$(cd "$4" && pwd)

rank() {  # the precedence of an exit code, highest first
  case $1 in 5) echo 5 ;; 2) echo 4 ;; 3) echo 3 ;; 4) echo 2 ;; 0) echo 0 ;; *) echo 6 ;; esac
}
worst=0
shopt -s nullglob
files=("$references"/*.json)
if [ ${#files[@]} -eq 0 ]; then
  echo "check-references: no reference file (*.json) in $references" >&2
  exit 2
fi
for file in "${files[@]}"; do
  stem=$(basename "$file" .json)
  echo "== $stem"
  status=0
  # --network host: the server's published port is 127.0.0.1:PORT of the host. The
  # user is the caller's, so that the reports belong to the job.
  "$engine" run --rm --network host --user "$(id -u):$(id -g)" \
    -v "$references:/references:ro" -v "$reports:/reports" \
    --entrypoint gearrattle "$image" --server "127.0.0.1:$port" \
    check --reference "/references/$stem.json" --junit "/reports/$stem.xml" --only-failures \
    || status=$?
  if [ "$(rank "$status")" -gt "$(rank "$worst")" ]; then worst=$status; fi
done
echo "check-references: ${#files[@]} reference file(s), exit $worst"
exit "$worst"
