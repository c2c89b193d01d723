# Scale-out end to end (label scaleout): redis-server and three gearrattle-server
# replicas on 127.0.0.1, the CLI sharding a sweep over them. Uses the e2e test Python
# and environment (tests/e2e/CMakeLists.txt) and redis-server from scripts/install-deps.sh.
if(NOT GEARRATTLE_TEST_PYTHON OR NOT (TARGET gearrattle AND TARGET gearrattle-server))
  message(STATUS "scale-out tests skipped: they need the e2e test Python and both binaries")
  return()
endif()
find_program(GEARRATTLE_REDIS_SERVER redis-server PATHS /usr/bin /usr/sbin)
if(NOT GEARRATTLE_REDIS_SERVER)
  message(WARNING "scale-out tests skipped: no redis-server (run scripts/install-deps.sh)")
  return()
endif()

add_test(NAME scaleout_sharded_sweep
  COMMAND ${GEARRATTLE_TEST_PYTHON} -m pytest -p no:cacheprovider -q -rs
          ${CMAKE_CURRENT_SOURCE_DIR}/test_scaleout.py)
set_tests_properties(scaleout_sharded_sweep PROPERTIES LABELS "e2e;scaleout" TIMEOUT 300
  ENVIRONMENT "GEARRATTLE_CLI_BIN=$<TARGET_FILE:gearrattle>;GEARRATTLE_SERVER_BIN=$<TARGET_FILE:gearrattle-server>;GEARRATTLE_REDIS_SERVER=${GEARRATTLE_REDIS_SERVER};PYTHONDONTWRITEBYTECODE=1")
