# gearrattle-bench: Google Benchmark suites of core (medians in docs/performance.md).
# It reaches into core/src for the one-evaluation micro-benchmarks, as the unit tests do.
add_executable(gearrattle-bench gearrattle_bench.cc dynamics_bench.cc peer_orbits.cc system_bench.cc)
target_link_libraries(gearrattle-bench PRIVATE gearrattle::core benchmark::benchmark
                      gearrattle::warnings)
# The test models (tests/unit/system_test_models.h) are the benchmarks' systems too.
target_include_directories(gearrattle-bench PRIVATE ${PROJECT_SOURCE_DIR}/core/src
                           ${PROJECT_SOURCE_DIR}/tests/unit)

# gearrattle-metrics-bench: the cost of the server's /metrics counting (server/src/metrics.h).
if(TARGET gearrattle::server)
  add_executable(gearrattle-metrics-bench metrics_bench.cc)
  target_link_libraries(gearrattle-metrics-bench PRIVATE gearrattle::server benchmark::benchmark
                        gearrattle::warnings)
endif()

# gearrattle-service-bench: the gRPC service over loopback beside a bare gRPC service
# (docs/performance.md, "Service").
if(TARGET gearrattle::server)
  add_executable(gearrattle-service-bench service_bench.cc)
  target_link_libraries(gearrattle-service-bench PRIVATE gearrattle::server benchmark::benchmark
                        gearrattle::warnings)
endif()

# stream_memory_short: a real gearrattle-server and a slow Python client over 10^6
# samples; the server's RSS must stay flat and its solver idle while the client stalls
# (the 10^8-sample measurement is the same script without --samples; see
# docs/performance.md). 16 MiB is a third of the 49 MB the stream carries, so a server
# that buffered the stream instead of waiting fails; throttled, it grew by about 2 MiB.
# Needs the interpreter found for the e2e tests.
if(TARGET gearrattle-server AND TARGET python_stubs AND GEARRATTLE_TEST_PYTHON)
  add_test(NAME stream_memory_short
    COMMAND ${GEARRATTLE_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/stream_memory.py
            --server $<TARGET_FILE:gearrattle-server> --samples 1000000 --stall-s 1
            --check --max-growth-mib 16)
  set_tests_properties(stream_memory_short PROPERTIES LABELS "e2e;perf" TIMEOUT 120
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
endif()
