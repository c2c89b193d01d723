add_executable(gearrattle-paper-cases paper_cases.cc)
target_link_libraries(gearrattle-paper-cases PRIVATE gearrattle::core gearrattle::warnings)
