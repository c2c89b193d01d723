# gearrattle-bench: Google Benchmark suites of core (medians in docs/performance.md).
add_executable(gearrattle-bench gearrattle_bench.cc)
target_link_libraries(gearrattle-bench PRIVATE gearrattle::core benchmark::benchmark
                      gearrattle::warnings)

# gearrattle-metrics-bench: the cost of the server's /metrics counting (server/src/metrics.h).
if(TARGET gearrattle::server)
  add_executable(gearrattle-metrics-bench metrics_bench.cc)
  target_link_libraries(gearrattle-metrics-bench PRIVATE gearrattle::server benchmark::benchmark
                        gearrattle::warnings)
endif()
