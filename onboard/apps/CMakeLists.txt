# SPDX-License-Identifier: Apache-2.0
# Host-side commands of the onboard component (`tofpilot decide`) and the dataset reader.
add_library(tofpilot_onboard_cli STATIC decide.cpp tof_csv.cpp)
add_library(tofpilot::onboard_cli ALIAS tofpilot_onboard_cli)
target_include_directories(tofpilot_onboard_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_onboard_cli PUBLIC tofpilot::onboard CLI11::CLI11)
tofpilot_warnings(tofpilot_onboard_cli)

# `tofpilot avoid`: the AvoidService behind DDS.
add_library(tofpilot_avoid_cli STATIC avoid_participant.cpp avoid_command.cpp)
add_library(tofpilot::avoid_cli ALIAS tofpilot_avoid_cli)
target_include_directories(tofpilot_avoid_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_avoid_cli PUBLIC tofpilot::onboard_service tofpilot::dds CLI11::CLI11)
tofpilot_warnings(tofpilot_avoid_cli)
