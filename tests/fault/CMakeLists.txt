# Fault, access and load tests: real gearrattle-server processes driven by pytest
# (labels fault, access, load). They reuse tests/e2e/server_process.py and the Python
# interpreter the e2e tests found (GEARRATTLE_TEST_PYTHON).
if(NOT (TARGET gearrattle AND TARGET gearrattle-server AND TARGET python_stubs))
  message(STATUS "fault tests skipped: they need gearrattle, gearrattle-server and python_stubs")
  return()
endif()
if(NOT GEARRATTLE_TEST_PYTHON)
  message(WARNING "fault tests skipped: no Python for the e2e tests (set GEARRATTLE_TEST_PYTHON)")
  return()
endif()

set(fault_environment
  "GEARRATTLE_CLI_BIN=$<TARGET_FILE:gearrattle>"
  "GEARRATTLE_SERVER_BIN=$<TARGET_FILE:gearrattle-server>"
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python:${PROJECT_SOURCE_DIR}/client/python"
  "PYTHONDONTWRITEBYTECODE=1")

function(gearrattle_fault_test name label timeout file)
  add_test(NAME ${name}
    COMMAND ${GEARRATTLE_TEST_PYTHON} -m pytest -p no:cacheprovider -q -rs -s -o faulthandler_timeout=60
            ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  set_tests_properties(${name} PROPERTIES LABELS "${label}" TIMEOUT ${timeout}
    ENVIRONMENT "${fault_environment}")
endfunction()

# name, label, timeout (s), test file
gearrattle_fault_test(fault_kill9_cache fault 180 test_kill9_cache.py)
gearrattle_fault_test(fault_cache_damage fault 120 test_cache_damage.py)
gearrattle_fault_test(fault_cancel_release fault 120 test_cancel_release.py)
gearrattle_fault_test(fault_sigterm_drain fault 120 test_sigterm_drain.py)
gearrattle_fault_test(access "fault;access" 120 test_access.py)
gearrattle_fault_test(load_short load 120 ../load/test_load_short.py)
# A 50 ms bound on a 2-core machine: not beside another test's load (the load test
# keeps both cores busy for 20 s).
set_tests_properties(fault_cancel_release PROPERTIES RUN_SERIAL TRUE)
