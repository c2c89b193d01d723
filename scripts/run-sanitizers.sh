#!/usr/bin/env bash
# The tests that exercise memory and concurrency, under AddressSanitizer +
# UndefinedBehaviorSanitizer (preset asan) and ThreadSanitizer (preset tsan). Only these
# test executables are built in the sanitizer trees, to keep CI within its budget:
#   asan: core - sweeps on threads, steady states, both solvers (SUNDIALS memory),
#         input validation, the tangent dynamics (Floquet, shooting, continuation,
#         Lyapunov, diagrams), the multi-harmonic and loose-gear closed forms, the power
#         integrals (closed forms and CVODES quadratures); service -
#         conversion, limits, the cache tiers and the in-process gRPC service with its
#         worker pool, streams, cancellation and the gearbox's borrowed workers.
#   tsan: the threaded sweeps and steady states, and the cache (single flight, LRU and
#         SQLite tiers used from many threads). Not the gRPC service: Debian's libgrpc
#         and abseil are not built with TSan, so it cannot see their locks and reports
#         races inside gRPC's own inline reactor and completion-queue code (seen:
#         InternalBindWriter against StartWrite under absl::Mutex, CallbackWithSuccessTag
#         handed over through the completion queue). ASan covers the service instead; a
#         TSan run of it needs gRPC built from source with -fsanitize=thread.
# Usage: scripts/run-sanitizers.sh [asan|tsan]...   (default: both)
# A finding stops the test at once (halt_on_error) and fails this script.
set -euo pipefail
cd "$(dirname "$0")/.."

asan_tests=(sweep_test sweep_plan_test steady_state_test exact_solver_test cvode_propagator_test
            input_validation_test conversion_test limits_test cache_test cache_bounds_test
            floquet_test periodic_orbit_test continuation_test lyapunov_test bifurcation_test
            rattle_test mesh_stiffness_test power_integrals_test system_arc_test system_engine_test
            system_lyapunov_test system_continuation_test system_simulate_test system_bifurcation_test averaged_metrics_test
            spectrum_test strobe_accelerator_test
            system_service_test
            service_test dynamics_service_test
            gearbox_service_test)
tsan_tests=(sweep_test sweep_plan_test steady_state_test cache_test cache_bounds_test)

export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"

run_preset() {
  local preset=$1
  shift
  local started=$SECONDS
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" --target "$@"
  local failed=()
  for test in "$@"; do
    local log="build/$preset/$test.log"
    if "build/$preset/bin/$test" --gtest_brief=1 >"$log" 2>&1; then
      echo "$preset: $test passed"
    else
      echo "$preset: $test FAILED (log: $log)"
      tail -n 60 "$log"
      failed+=("$test")
    fi
  done
  echo "$preset: $(( SECONDS - started )) s"
  [ ${#failed[@]} -eq 0 ]
}

presets=("$@")
[ ${#presets[@]} -eq 0 ] && presets=(asan tsan)
status=0
for preset in "${presets[@]}"; do
  case "$preset" in
    asan) run_preset asan "${asan_tests[@]}" || status=1 ;;
    tsan) run_preset tsan "${tsan_tests[@]}" || status=1 ;;
    *) echo "unknown preset '$preset' (asan or tsan)" >&2; exit 2 ;;
  esac
done
exit $status
