# SPDX-License-Identifier: Apache-2.0
# build/bin/tofpilot: one executable, git-style subcommands from every component's apps/.
add_executable(tofpilot tofpilot_main.cpp)
target_link_libraries(tofpilot PRIVATE tofpilot::avoid_cli tofpilot::dds_cli tofpilot::sim_cli
                      tofpilot::ground_cli tofpilot::bridge_cli CLI11::CLI11)
target_compile_definitions(tofpilot PRIVATE TOFPILOT_VERSION="${PROJECT_VERSION}")
tofpilot_warnings(tofpilot)
