# SPDX-License-Identifier: Apache-2.0
# Host-side commands of the onboard component (`tofpilot decide`) and the dataset reader.
add_library(tofpilot_onboard_cli STATIC decide.cpp tof_csv.cpp)
add_library(tofpilot::onboard_cli ALIAS tofpilot_onboard_cli)
target_include_directories(tofpilot_onboard_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_onboard_cli PUBLIC tofpilot::onboard CLI11::CLI11)
tofpilot_warnings(tofpilot_onboard_cli)
