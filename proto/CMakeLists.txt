# gearrattle_proto: messages and gRPC stubs generated from proto/ (the import root), kept
# in a target of its own because generated code compiles slowly.
set(GEARRATTLE_PROTOS
  ${CMAKE_CURRENT_SOURCE_DIR}/gearrattle/v1/options.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/gearrattle/v1/gearrattle.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/google/rpc/status.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/google/rpc/error_details.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/grpc/health/v1/health.proto
)
add_library(gearrattle_proto ${GEARRATTLE_PROTOS} support/status_code_name.cc)
add_library(gearrattle::proto ALIAS gearrattle_proto)
target_link_libraries(gearrattle_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
set(GEARRATTLE_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${GEARRATTLE_PROTO_OUT})
target_include_directories(gearrattle_proto SYSTEM PUBLIC ${GEARRATTLE_PROTO_OUT})
target_include_directories(gearrattle_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
protobuf_generate(TARGET gearrattle_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${GEARRATTLE_PROTO_OUT})
get_target_property(GRPC_CPP_PLUGIN gRPC::grpc_cpp_plugin LOCATION)
protobuf_generate(TARGET gearrattle_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=${GRPC_CPP_PLUGIN}"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${GEARRATTLE_PROTO_OUT})
set_target_properties(gearrattle_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
