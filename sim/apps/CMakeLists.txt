# SPDX-License-Identifier: Apache-2.0
# `tofpilot sim ...` (host only).
add_library(tofpilot_sim_cli STATIC sim_command.cpp bench_command.cpp dds_lockstep.cpp dds_paced.cpp
            demo_command.cpp bench_loop.cpp spawn_self.cpp crtp_udp.cpp)
add_library(tofpilot::sim_cli ALIAS tofpilot_sim_cli)
target_include_directories(tofpilot_sim_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_sim_cli PUBLIC tofpilot::sim tofpilot::dds CLI11::CLI11
                      PRIVATE nlohmann_json::nlohmann_json)
tofpilot_warnings(tofpilot_sim_cli)
