# SPDX-License-Identifier: Apache-2.0
# The drone-side app, compile-checked for the Cortex-M4F against our declarations of the
# documented firmware API (check/firmware_api.h). Built by the cortex-m4 preset (tools/m4-bench
# runs it in CI); the real build happens inside a crazyflie-firmware checkout (README.md).
add_library(tofpilot_crazyflie_app_check OBJECT
  src/tofpilot_app.cpp
  ${PROJECT_SOURCE_DIR}/bridge/src/tof_framing.cpp
  ${PROJECT_SOURCE_DIR}/bridge/src/crtp.cpp)
target_include_directories(tofpilot_crazyflie_app_check PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/check
  ${PROJECT_SOURCE_DIR}/bridge/include)
target_compile_definitions(tofpilot_crazyflie_app_check PRIVATE TOFPILOT_COMPILE_CHECK)
target_link_libraries(tofpilot_crazyflie_app_check PRIVATE tofpilot::onboard)
target_compile_options(tofpilot_crazyflie_app_check PRIVATE -fno-exceptions -fno-rtti)
tofpilot_warnings(tofpilot_crazyflie_app_check)
