# Clients of gearrattle-server. They link the generated proto library, never core: the
# wire API is their only contract with the numerics.
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3.10 REQUIRED)

# gearrattle: the command-line client. Everything but main() is the library
# gearrattle::cli, which the CLI's unit tests (tests/cli) link too.
file(GLOB gearrattle_cli_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/commands/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/check/*.cc)
list(REMOVE_ITEM gearrattle_cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cc)
add_library(gearrattle_cli STATIC ${gearrattle_cli_sources})
add_library(gearrattle::cli ALIAS gearrattle_cli)
target_include_directories(gearrattle_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gearrattle_cli PUBLIC gearrattle::proto nlohmann_json::nlohmann_json
                      PRIVATE gearrattle::warnings)
if(TARGET CLI11::CLI11)
  target_link_libraries(gearrattle_cli PUBLIC CLI11::CLI11)
endif()
target_compile_definitions(gearrattle_cli PRIVATE GEARRATTLE_VERSION="${PROJECT_VERSION}")

add_executable(gearrattle cli/main.cc)
target_link_libraries(gearrattle PRIVATE gearrattle::cli gearrattle::warnings)
target_compile_definitions(gearrattle PRIVATE GEARRATTLE_VERSION="${PROJECT_VERSION}")

# python_stubs: the generated modules of the Python package `gearrattle` (client/python),
# written into <build>/python/gearrattle so that, with PYTHONPATH=<build>/python:client/python,
# the hand-written package (whose __init__ extends its __path__ over every `gearrattle`
# directory on sys.path) finds them as gearrattle.v1 and gearrattle._rpc. The API stubs
# keep their proto path (gearrattle/v1/); google.rpc and the health messages go under
# gearrattle/_rpc/, never under top-level google/ or grpc/ names that belong to other
# packages. client/python/setup.py generates the same layout when the package is installed.
find_program(GEARRATTLE_GRPC_PYTHON_PLUGIN grpc_python_plugin)
if(GEARRATTLE_GRPC_PYTHON_PLUGIN)
  set(GEARRATTLE_PYTHON_OUT ${CMAKE_BINARY_DIR}/python)
  set(GEARRATTLE_PYTHON_RPC_OUT ${GEARRATTLE_PYTHON_OUT}/gearrattle/_rpc)
  set(python_support_protos
    google/rpc/status.proto
    google/rpc/error_details.proto
    grpc/health/v1/health.proto)
  set(python_outputs
    ${GEARRATTLE_PYTHON_OUT}/gearrattle/v1/options_pb2.py
    ${GEARRATTLE_PYTHON_OUT}/gearrattle/v1/gearrattle_pb2.py
    ${GEARRATTLE_PYTHON_OUT}/gearrattle/v1/gearrattle_pb2_grpc.py
    ${GEARRATTLE_PYTHON_RPC_OUT}/google/rpc/status_pb2.py
    ${GEARRATTLE_PYTHON_RPC_OUT}/google/rpc/error_details_pb2.py
    ${GEARRATTLE_PYTHON_RPC_OUT}/grpc/health/v1/health_pb2.py)
  set(python_proto_sources ${PROJECT_SOURCE_DIR}/proto/gearrattle/v1/gearrattle.proto
    ${PROJECT_SOURCE_DIR}/proto/gearrattle/v1/options.proto)
  foreach(proto ${python_support_protos})
    list(APPEND python_proto_sources ${PROJECT_SOURCE_DIR}/proto/${proto})
  endforeach()
  add_custom_command(
    OUTPUT ${python_outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GEARRATTLE_PYTHON_RPC_OUT}
    COMMAND protobuf::protoc
      --proto_path=${PROJECT_SOURCE_DIR}/proto
      --python_out=${GEARRATTLE_PYTHON_OUT}
      --grpc_python_out=${GEARRATTLE_PYTHON_OUT}
      --plugin=protoc-gen-grpc_python=${GEARRATTLE_GRPC_PYTHON_PLUGIN}
      gearrattle/v1/options.proto gearrattle/v1/gearrattle.proto
    COMMAND protobuf::protoc
      --proto_path=${PROJECT_SOURCE_DIR}/proto
      --python_out=${GEARRATTLE_PYTHON_RPC_OUT}
      ${python_support_protos}
    DEPENDS ${python_proto_sources}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/proto
    COMMENT "Generating Python stubs in ${GEARRATTLE_PYTHON_OUT}/gearrattle"
    VERBATIM)
  add_custom_target(python_stubs ALL DEPENDS ${python_outputs})
else()
  message(STATUS "grpc_python_plugin not found: no python_stubs target")
endif()
