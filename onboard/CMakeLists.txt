# SPDX-License-Identifier: Apache-2.0
# tofpilot::onboard — the allocation-free avoidance core (host and Cortex-M4), and what runs it
# on the drone: the Crazyflie app (crazyflie/) and the Cortex-M4 bench (port/cortex_m4/).
add_library(tofpilot_onboard STATIC
  src/avoidance_core.cpp
  src/features.cpp
  src/obstacle_memory.cpp
  src/paper_policy.cpp
  src/setpoint_shaper.cpp
  src/supervisor.cpp
  src/tofpilot_policy.cpp)
add_library(tofpilot::onboard ALIAS tofpilot_onboard)
target_include_directories(tofpilot_onboard PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(tofpilot_onboard PUBLIC cxx_std_20)
# float32 maths exactly as written (no FMA contraction), so host and Cortex-M4 give identical
# bits.
target_compile_options(tofpilot_onboard PRIVATE -ffp-contract=off)
tofpilot_drone_code(tofpilot_onboard)
tofpilot_warnings(tofpilot_onboard)

# The drone app: compile-checked on every build (host and cortex-m4) against our declarations
# of the firmware API.
add_subdirectory(crazyflie)

if(TOFPILOT_ONBOARD_ONLY)
  if(CMAKE_SYSTEM_PROCESSOR STREQUAL "arm")
    add_subdirectory(port/cortex_m4)
  endif()
else()
  add_subdirectory(port/cortex_m4/host)
  if(TOFPILOT_BUILD_TESTING OR TOFPILOT_BUILD_BENCHMARKS)
    # The plain reference extractor: the oracle of features_test, the baseline of core_bench.
    add_library(tofpilot_onboard_reference STATIC test/reference_features.cpp)
    target_include_directories(tofpilot_onboard_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/test)
    target_link_libraries(tofpilot_onboard_reference PUBLIC tofpilot::onboard)
    tofpilot_warnings(tofpilot_onboard_reference)
  endif()
  if(TOFPILOT_BUILD_TESTING)
    add_subdirectory(test)
  endif()
  if(TOFPILOT_BUILD_BENCHMARKS)
    add_subdirectory(bench)
  endif()
endif()
