# gearrattle_server_lib: the gRPC service, proto <-> core conversion and the cache.
# gearrattle-server: the executable (flags, signals, health, reflection).
file(GLOB server_cache_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cache/*.cc)
file(GLOB server_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
if(NOT server_cache_sources AND NOT server_sources)
  return()  # nothing written yet
endif()
# cpp-httplib serves /metrics (src/metrics_http.cc). Debian ships it as a shared library
# with a pkg-config file only, no CMake config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# hiredis (Redis cache backend) ships a pkg-config file but no CMake config either.
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
add_library(gearrattle_server_lib ${server_cache_sources} ${server_sources})
add_library(gearrattle::server ALIAS gearrattle_server_lib)
target_include_directories(gearrattle_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gearrattle_server_lib
  PUBLIC gearrattle::core gearrattle::proto gRPC::grpc++ spdlog::spdlog
  PRIVATE SQLite::SQLite3 OpenSSL::Crypto PkgConfig::CPP_HTTPLIB PkgConfig::HIREDIS
          gearrattle::warnings)
target_compile_definitions(gearrattle_server_lib PRIVATE
  GEARRATTLE_VERSION="${PROJECT_VERSION}"
  GEARRATTLE_BUILD_INFO="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
  add_executable(gearrattle-server main.cc)
  target_link_libraries(gearrattle-server PRIVATE gearrattle::server gRPC::grpc++_reflection
                        gearrattle::warnings)
endif()
