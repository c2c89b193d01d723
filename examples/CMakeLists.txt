add_executable(gearrattle-paper-cases paper_cases.cc)
target_link_libraries(gearrattle-paper-cases PRIVATE gearrattle::core gearrattle::warnings)

add_executable(gearrattle-reproduce reproduce_paper.cc)
target_link_libraries(gearrattle-reproduce PRIVATE gearrattle::core gearrattle::warnings)
