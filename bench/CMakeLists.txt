# gearrattle-bench: Google Benchmark suites of core (medians in docs/performance.md).
add_executable(gearrattle-bench gearrattle_bench.cc)
target_link_libraries(gearrattle-bench PRIVATE gearrattle::core benchmark::benchmark
                      gearrattle::warnings)
