# SPDX-License-Identifier: Apache-2.0
# `tofpilot topic` (host only).
add_library(tofpilot_dds_cli STATIC topic_command.cpp message_json.cpp bench_command.cpp)
add_library(tofpilot::dds_cli ALIAS tofpilot_dds_cli)
target_include_directories(tofpilot_dds_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_dds_cli PUBLIC tofpilot::dds CLI11::CLI11 nlohmann_json::nlohmann_json
                      PRIVATE yaml-cpp)
tofpilot_warnings(tofpilot_dds_cli)
