# Reference runs in CI (GitHub Actions): build the gearrattle-server image, start it,
# re-run the pinned references of examples/ci/references with `gearrattle check`, and
# publish the JUnit reports as the job's test results. Copy to
# .github/workflows/reference-runs.yml to use it.
#
# The steps are the scripts beside this file, so that they run the same anywhere:
# scripts/run-container-tests.sh runs every `run` step below with podman, against the
# image it has just built from docker/Dockerfile (tests/container/test_ci_example.py).
# A mismatch fails the check step with exit 4; the report says which field of which case.
# To refresh the references after an intended change (a new model version), see
# examples/ci/README.md.
name: reference-runs

on:
  push:
  pull_request:

permissions:
  contents: read
  checks: write  # the JUnit report becomes a check run with one result per case

jobs:
  reference-runs:
    runs-on: ubuntu-22.04
    timeout-minutes: 60
    env:
      IMAGE: gearrattle-server:ci
      CONTAINER_NAME: gearrattle
      PORT: "50051"
      REPORTS: out/reference-runs
    steps:
      - uses: actions/checkout@v4

      - name: Build the server image
        run: docker build -f docker/Dockerfile -t "$IMAGE" .

      - name: Start the server
        run: bash examples/ci/start-server.sh "$IMAGE" "$CONTAINER_NAME" "$PORT"

      - name: Check the pinned references
        run: bash examples/ci/check-references.sh "$IMAGE" "$PORT" examples/ci/references "$REPORTS"

      - name: Publish the JUnit reports
        if: always()
        uses: mikepenz/action-junit-report@v4
        with:
          report_paths: ${{ env.REPORTS }}/*.xml
          detailed_summary: true

      - name: Keep the reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: reference-runs
          path: ${{ env.REPORTS }}

      - name: Stop the server
        if: always()
        run: bash examples/ci/stop-server.sh "$CONTAINER_NAME"
