# Deployment tests (label deploy), pytest on real binaries:
#   deploy_files    docker/ (Dockerfiles, compose.yaml, haproxy.cfg, k8s/) checked
#                   statically: the YAML parses, paths, programs, flags and ports exist
#                   and agree (well under a second). scripts/run-container-tests.sh runs
#                   the containers themselves.
#   deploy_ci_example  examples/ci (the example pipeline) checked statically; the
#                   container tests run it.
#   deploy_metrics  /metrics of real gearrattle-server processes scraped after known
#                   requests (a few seconds).
# The interpreter is the e2e tests' (tests/e2e/CMakeLists.txt, added before this folder),
# which must also have PyYAML here.
if(NOT GEARRATTLE_TEST_PYTHON)
  message(STATUS "deploy tests skipped: the e2e tests found no Python to run them")
  return()
endif()
execute_process(COMMAND ${GEARRATTLE_TEST_PYTHON} -c "import yaml"
                RESULT_VARIABLE yaml_result OUTPUT_QUIET ERROR_QUIET)
if(NOT yaml_result EQUAL 0)
  message(WARNING "deploy tests skipped: ${GEARRATTLE_TEST_PYTHON} cannot import yaml "
                  "(Debian: python3-yaml)")
  return()
endif()

set(deploy_environment
  "GEARRATTLE_CLI_BIN=$<TARGET_FILE:gearrattle>"
  "GEARRATTLE_SERVER_BIN=$<TARGET_FILE:gearrattle-server>"
  "PYTHONDONTWRITEBYTECODE=1")
# -p no:cacheprovider: no .pytest_cache in the source tree; -rs: say why anything skipped.
set(deploy_pytest_flags -p no:cacheprovider -q -rs)

function(gearrattle_deploy_test name script labels)
  add_test(NAME ${name}
    COMMAND ${GEARRATTLE_TEST_PYTHON} -m pytest ${deploy_pytest_flags}
            ${CMAKE_CURRENT_SOURCE_DIR}/${script})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 300
    ENVIRONMENT "${deploy_environment}")
endfunction()

gearrattle_deploy_test(deploy_files test_deploy_files.py "deploy")
gearrattle_deploy_test(deploy_ci_example test_ci_example_files.py "deploy")
gearrattle_deploy_test(deploy_metrics test_metrics.py "deploy;e2e")
