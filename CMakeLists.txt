# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.25)
project(tofpilot VERSION 0.1.0 DESCRIPTION "ToF-based obstacle avoidance middleware for nano-drones"
        LANGUAGES C CXX)

option(TOFPILOT_ONBOARD_ONLY "Build only onboard/ (cross builds: no host tools, no tests)" OFF)
option(TOFPILOT_BUILD_TESTING "Build unit and integration tests" ON)
option(TOFPILOT_BUILD_BENCHMARKS "Build Google Benchmark targets" ON)
option(TOFPILOT_WERROR "Treat warnings in tofpilot code as errors" OFF)
option(TOFPILOT_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
set(TOFPILOT_SANITIZER "" CACHE STRING "Sanitizers for host builds, e.g. address,undefined")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(TOFPILOT_CCACHE ccache)
if(TOFPILOT_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${TOFPILOT_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${TOFPILOT_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TofpilotWarnings)
include(TofpilotSanitizers)

# The datasets live beside the repository (GPL data, never copied in).
set(TOFPILOT_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "Directory holding datasets/matrix_tof and datasets/matrix_tof_golden")

add_subdirectory(onboard)

if(NOT TOFPILOT_ONBOARD_ONLY)
  find_package(CLI11 REQUIRED)
  if(TOFPILOT_BUILD_TESTING)
    enable_testing()
    find_package(GTest REQUIRED)
    include(TofpilotAddGtest)
    add_subdirectory(tests)
  endif()
  if(TOFPILOT_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
  endif()
  add_subdirectory(onboard/apps)
  add_subdirectory(onboard/port/cortex_m4/host)
  add_subdirectory(tools/cli)
  if(TOFPILOT_BUILD_TESTING)
    add_subdirectory(onboard/test)
  endif()
  if(TOFPILOT_BUILD_BENCHMARKS)
    add_subdirectory(onboard/bench)
  endif()
  if(TOFPILOT_BUILD_FUZZERS)
    add_subdirectory(onboard/fuzz)
  endif()
endif()
