# End-to-end tests: real gearrattle-server processes and the real gearrattle CLI, driven
# by pytest (label e2e). They need a Python with grpcio, numpy, matplotlib and pytest:
# Debian's /usr/bin/python3 has them, while a pyenv or venv python3 earlier in PATH
# usually does not, so the interpreter is chosen by what it can import.
if(NOT (TARGET gearrattle AND TARGET gearrattle-server))
  message(STATUS "e2e tests skipped: they need the gearrattle and gearrattle-server targets")
  return()
endif()

set(GEARRATTLE_TEST_PYTHON "" CACHE FILEPATH
    "Python 3 with grpcio, numpy, matplotlib and pytest, for the e2e tests")
if(NOT GEARRATTLE_TEST_PYTHON)
  find_program(path_python3 python3)
  foreach(candidate /usr/bin/python3 ${path_python3})
    if(EXISTS ${candidate})
      execute_process(
        COMMAND ${candidate} -c "import grpc, google.protobuf, numpy, matplotlib, pytest"
        RESULT_VARIABLE import_result OUTPUT_QUIET ERROR_QUIET)
      if(import_result EQUAL 0)
        set(GEARRATTLE_TEST_PYTHON ${candidate} CACHE FILEPATH
            "Python 3 with grpcio, numpy, matplotlib and pytest, for the e2e tests" FORCE)
        break()
      endif()
    endif()
  endforeach()
endif()
if(NOT GEARRATTLE_TEST_PYTHON)
  message(WARNING "e2e tests skipped: no python3 can import grpc, numpy, matplotlib and "
                  "pytest (set GEARRATTLE_TEST_PYTHON)")
  return()
endif()

set(e2e_environment
  "GEARRATTLE_CLI_BIN=$<TARGET_FILE:gearrattle>"
  "GEARRATTLE_SERVER_BIN=$<TARGET_FILE:gearrattle-server>"
  "GEARRATTLE_REFERENCE=${PROJECT_SOURCE_DIR}/tests/data/public_reference.json"
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python:${PROJECT_SOURCE_DIR}/client/python"
  "PYTHONDONTWRITEBYTECODE=1"
  "MPLBACKEND=Agg")
# -p no:cacheprovider: no .pytest_cache in the source tree; -rs: say why anything skipped.
set(pytest_flags -p no:cacheprovider -q -rs)

add_test(NAME e2e_cli
  COMMAND ${GEARRATTLE_TEST_PYTHON} -m pytest ${pytest_flags}
          ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py)
set_tests_properties(e2e_cli PROPERTIES LABELS "e2e" TIMEOUT 300
  ENVIRONMENT "${e2e_environment}")

# check and pin as a CI pipeline uses them: every result kind pinned and re-checked, the
# JUnit report, the version warning.
add_test(NAME e2e_reference_runs
  COMMAND ${GEARRATTLE_TEST_PYTHON} -m pytest ${pytest_flags}
          ${CMAKE_CURRENT_SOURCE_DIR}/test_reference_runs.py)
set_tests_properties(e2e_reference_runs PROPERTIES LABELS "e2e" TIMEOUT 300
  ENVIRONMENT "${e2e_environment}")

if(TARGET python_stubs)
  # Python tests that need one server for the whole file: run_with_server.py starts it
  # and exports its address as GEARRATTLE_SERVER.
  function(add_e2e_test_with_server name test_file timeout)
    add_test(NAME ${name}
      COMMAND ${GEARRATTLE_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_with_server.py
              $<TARGET_FILE:gearrattle-server> --
              ${pytest_flags} ${CMAKE_CURRENT_SOURCE_DIR}/${test_file})
    set_tests_properties(${name} PROPERTIES LABELS "e2e" TIMEOUT ${timeout}
      ENVIRONMENT "${e2e_environment}")
  endfunction()

  add_e2e_test_with_server(e2e_python_client test_python_client.py 300)
  # Coupled systems: `steady --system` and the Python System type (docs/systems.md).
  add_e2e_test_with_server(e2e_systems test_systems.py 300)
  # Drivelines in physical terms: `driveline --file` and the Python Driveline type.
  add_e2e_test_with_server(e2e_drivelines test_drivelines.py 300)
  # The dynamics commands and Python methods (continue, lyapunov, bifurcation, orbit).
  add_test(NAME e2e_dynamics
    COMMAND ${GEARRATTLE_TEST_PYTHON} -m pytest ${pytest_flags}
            ${CMAKE_CURRENT_SOURCE_DIR}/test_dynamics.py)
  set_tests_properties(e2e_dynamics PROPERTIES LABELS "e2e" TIMEOUT 300
    ENVIRONMENT "${e2e_environment}")
  # The rattle commands and Python methods (harmonics, loose gears, gearbox, rattle map).
  add_test(NAME e2e_rattle
    COMMAND ${GEARRATTLE_TEST_PYTHON} -m pytest ${pytest_flags}
            ${CMAKE_CURRENT_SOURCE_DIR}/test_rattle.py)
  set_tests_properties(e2e_rattle PROPERTIES LABELS "e2e" TIMEOUT 300
    ENVIRONMENT "${e2e_environment}")
  # The time-varying mesh stiffness flags and Python keywords (Meissner, common period).
  add_test(NAME e2e_mesh_stiffness
    COMMAND ${GEARRATTLE_TEST_PYTHON} -m pytest ${pytest_flags}
            ${CMAKE_CURRENT_SOURCE_DIR}/test_mesh_stiffness.py)
  set_tests_properties(e2e_mesh_stiffness PROPERTIES LABELS "e2e" TIMEOUT 300
    ENVIRONMENT "${e2e_environment}")
  # The paper's figures through the service (python -m gearrattle.reproduce), checked on
  # the CSV data behind them. About 15-45 s, most of it the threshold bisections.
  add_e2e_test_with_server(e2e_paper_reproduction test_paper_reproduction.py 600)

  # >= 50 malformed requests against a real server, then the same classes through the CLI.
  add_test(NAME e2e_bad_input_catalogue
    COMMAND ${GEARRATTLE_TEST_PYTHON} -m pytest ${pytest_flags}
            ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_input_catalogue.py)
  set_tests_properties(e2e_bad_input_catalogue PROPERTIES LABELS "e2e" TIMEOUT 300
    ENVIRONMENT "${e2e_environment}")
endif()
