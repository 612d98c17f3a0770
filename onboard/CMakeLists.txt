# SPDX-License-Identifier: Apache-2.0
# tofpilot::onboard — the allocation-free avoidance core (host and Cortex-M4).
add_library(tofpilot_onboard STATIC
  src/avoidance_core.cpp
  src/features.cpp
  src/paper_policy.cpp
  src/setpoint_shaper.cpp
  src/supervisor.cpp)
add_library(tofpilot::onboard ALIAS tofpilot_onboard)
target_include_directories(tofpilot_onboard PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(tofpilot_onboard PUBLIC cxx_std_20)
# Freestanding-friendly: no exceptions, no RTTI; float32 maths exactly as written (no FMA
# contraction), so host and Cortex-M4 give identical bits.
target_compile_options(tofpilot_onboard PRIVATE -fno-exceptions -fno-rtti -ffp-contract=off)
tofpilot_warnings(tofpilot_onboard)

if(TOFPILOT_ONBOARD_ONLY AND CMAKE_SYSTEM_PROCESSOR STREQUAL "arm")
  add_subdirectory(port/cortex_m4)
  add_subdirectory(crazyflie)
endif()
