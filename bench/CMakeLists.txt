# gearrattle-bench: Google Benchmark suites of core (medians in docs/performance.md).
# It reaches into core/src for the one-evaluation micro-benchmarks, as the unit tests do.
add_executable(gearrattle-bench gearrattle_bench.cc peer_orbits.cc)
target_link_libraries(gearrattle-bench PRIVATE gearrattle::core benchmark::benchmark
                      gearrattle::warnings)
target_include_directories(gearrattle-bench PRIVATE ${PROJECT_SOURCE_DIR}/core/src)

# gearrattle-metrics-bench: the cost of the server's /metrics counting (server/src/metrics.h).
if(TARGET gearrattle::server)
  add_executable(gearrattle-metrics-bench metrics_bench.cc)
  target_link_libraries(gearrattle-metrics-bench PRIVATE gearrattle::server benchmark::benchmark
                        gearrattle::warnings)
endif()
