cmake_minimum_required(VERSION 3.18)
project(herding_defense VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# compile_commands.json for clang-tidy (tools/tidy.sh).
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# A fresh clone on a machine that built before compiles only what changed (tools/setup.sh sets
# CCACHE_BASEDIR to the source root, so clones in other folders share the cache).
find_program(HERDING_CCACHE ccache)
if(HERDING_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${HERDING_CCACHE})
endif()

option(HERDING_BUILD_TESTS "Build the unit and scenario tests" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)

# Warnings are a property of our own targets, never of the whole build.
add_library(herding_warnings INTERFACE)
target_compile_options(herding_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor)

add_subdirectory(common)
add_subdirectory(idl)
add_subdirectory(agents)
add_subdirectory(tools)

if(HERDING_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
