# libFuzzer targets (configure with the fuzz preset: clang, -fsanitize=fuzzer-no-link
# plus ASan and UBSan on every library, -fsanitize=fuzzer on these executables).
#
# Each fuzzer also runs as a short ctest (label fuzz): GEARRATTLE_FUZZ_SECONDS of
# fuzzing from the committed seeds in corpus/<name>/. New inputs go to a corpus
# directory in the build tree, never into the sources; crashes land in
# <build>/tests/fuzz/artifacts/. Longer runs: docs/operations.md, "Reliability".
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GEARRATTLE_BUILD_FUZZERS needs clang (use the fuzz preset)")
endif()

set(GEARRATTLE_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz ctest fuzzes for")

function(gearrattle_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN} gearrattle::warnings)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
  file(MAKE_DIRECTORY ${work}/corpus ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  # -timeout: one input over 10 s is a hang (the targets bound their own work to
  # about 2.5 s); -rss_limit_mb: a leak or an unbounded buffer shows as a finding.
  add_test(NAME ${name}
    COMMAND ${name} -max_total_time=${GEARRATTLE_FUZZ_SECONDS} -timeout=10
            -rss_limit_mb=2048 -print_final_stats=1
            -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}-
            ${work}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(${name} PROPERTIES LABELS "fuzz"
    TIMEOUT 300 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")
endfunction()

gearrattle_fuzzer(fuzz_request_validation gearrattle::server)
gearrattle_fuzzer(fuzz_solvers gearrattle::core)
