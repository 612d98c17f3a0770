# SPDX-License-Identifier: Apache-2.0
# The drone-side app, compile-checked against our declarations of the documented firmware API
# (check/firmware_api.h): for the Cortex-M4F by the cortex-m4 preset (tools/m4-bench runs it in
# CI) and for the host by every other build. The real build happens inside a
# crazyflie-firmware checkout (README.md). It links drone-side code only.
add_library(tofpilot_crazyflie_app_check OBJECT src/tofpilot_app.cpp)
target_include_directories(tofpilot_crazyflie_app_check PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/check)
target_compile_definitions(tofpilot_crazyflie_app_check PRIVATE TOFPILOT_COMPILE_CHECK)
target_link_libraries(tofpilot_crazyflie_app_check PRIVATE tofpilot::onboard tofpilot::protocol)
tofpilot_drone_code(tofpilot_crazyflie_app_check)
tofpilot_warnings(tofpilot_crazyflie_app_check)
