include(GoogleTest)

# The checkout's tests/data path, compiled into one small library (test_data_dir.cc says why).
add_library(gearrattle_test_data STATIC support/test_data_dir.cc)
target_include_directories(gearrattle_test_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(gearrattle_test_data PRIVATE
  GEARRATTLE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# One executable per unit; labels let the quick set run alone (ctest -L unit).
function(gearrattle_unit_test name)
  add_executable(${name} unit/${name}.cc)
  target_link_libraries(${name} PRIVATE gearrattle::core gearrattle_test_data GTest::gtest_main
                        gearrattle::warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/core/src ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} PROPERTIES LABELS "unit;core" DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cc)
foreach(source ${unit_sources})
  get_filename_component(name ${source} NAME_WE)
  gearrattle_unit_test(${name})
endforeach()
# Meissner's monodromy from Eigen's matrix exponential, independent of our closed forms.
target_link_libraries(mesh_stiffness_test PRIVATE Eigen3::Eigen)
# The system engine's internals are Eigen types.
foreach(test system_arc_test system_engine_test system_lyapunov_test system_continuation_test
             strobe_accelerator_test
             system_simulate_test system_bifurcation_test spectrum_test)
  if(TARGET ${test})
    target_link_libraries(${test} PRIVATE Eigen3::Eigen)
  endif()
endforeach()

if(TARGET gearrattle::server)
  # Service and cache tests: an in-process server, real SQLite files in a temp dir.
  file(GLOB service_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/service/*_test.cc)
  foreach(source ${service_sources})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE gearrattle::server GTest::gtest_main GTest::gmock
                          gearrattle::warnings)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    gtest_discover_tests(${name} PROPERTIES LABELS "service" DISCOVERY_TIMEOUT 60)
  endforeach()
  if(TARGET cache_test)
    # The cache tests damage entries in the SQLite file through a connection of their own.
    target_link_libraries(cache_test PRIVATE SQLite::SQLite3)
  endif()
endif()

if(TARGET gearrattle::cli)
  # The CLI's own logic without a server: reference files, comparisons, reports.
  file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cc)
  foreach(source ${cli_sources})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE gearrattle::cli GTest::gtest_main gearrattle::warnings)
    gtest_discover_tests(${name} PROPERTIES LABELS "unit;cli" DISCOVERY_TIMEOUT 60)
  endforeach()
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/CMakeLists.txt)
  add_subdirectory(e2e)
  add_subdirectory(scaleout)  # after e2e: it reuses GEARRATTLE_TEST_PYTHON
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fault/CMakeLists.txt)
  add_subdirectory(fault)  # after e2e: it reuses GEARRATTLE_TEST_PYTHON
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/deploy/CMakeLists.txt)
  add_subdirectory(deploy)
endif()
if(GEARRATTLE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Small files with one job: no source file of core/ or server/ over 600 lines (functions
# are held to 100 lines by clang-tidy, scripts/run-static-checks.sh).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME source_file_sizes
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/style/check_source_sizes.py
            ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/server)
  set_tests_properties(source_file_sizes PROPERTIES LABELS "unit;style")
endif()
