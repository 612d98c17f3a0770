# SPDX-License-Identifier: Apache-2.0
# tofpilot::bridge — the Crazyflie bridge: CRTP codec, commands, the app-channel ToF framing.
add_library(tofpilot_bridge STATIC src/crtp.cpp src/tof_framing.cpp)
add_library(tofpilot::bridge ALIAS tofpilot_bridge)
target_include_directories(tofpilot_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tofpilot_bridge PUBLIC cxx_std_20)
tofpilot_warnings(tofpilot_bridge)

if(TOFPILOT_BUILD_TESTING)
  add_subdirectory(test)
endif()
