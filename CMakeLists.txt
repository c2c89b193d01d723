cmake_minimum_required(VERSION 3.25)
project(GearRattle VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Gear rattle simulation: exact and CVODE solvers, gRPC service")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Every executable lands in <build>/bin so scripts and tests find them in one place.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(GEARRATTLE_BUILD_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(GEARRATTLE_BUILD_BENCH "Build the Google Benchmark suites" ${PROJECT_IS_TOP_LEVEL})
option(GEARRATTLE_BUILD_SERVICE "Build proto/, server/ and client/ (needs gRPC)" ON)
option(GEARRATTLE_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)

# ccache with paths hashed relative to the checkout and the build directory left out of
# the hash: every CI run is a fresh clone at a new path, and the server image builds the
# same sources under /src, so this is what lets one build's objects serve the next
# (scripts/run-container-tests.sh mounts the host's cache into the image build).
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
      CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1 ${CCACHE_PROGRAM})
endif()

# Warnings as an interface target, linked privately by every project target.
add_library(gearrattle_warnings INTERFACE)
add_library(gearrattle::warnings ALIAS gearrattle_warnings)
target_compile_options(gearrattle_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual)

# Debian 12 ships configs for SUNDIALS, Eigen, GTest, benchmark, spdlog and gRPC;
# Protobuf only through CMake's FindProtobuf module.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(examples)

if(GEARRATTLE_BUILD_SERVICE)
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(SQLite3 REQUIRED)
  find_package(OpenSSL REQUIRED)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/proto/CMakeLists.txt)
    add_subdirectory(proto)
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
    add_subdirectory(server)
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/client/CMakeLists.txt)
    add_subdirectory(client)
  endif()
endif()

if(GEARRATTLE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(GEARRATTLE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
