# SPDX-License-Identifier: Apache-2.0
# Host converter of tools/m4-bench: dataset CSV -> frames.bin + the host core's decisions,
# and comparison of the Cortex-M4 decisions with them. Host builds only.
add_executable(tofpilot_m4_bench_host m4_bench_host.cpp)
target_include_directories(tofpilot_m4_bench_host PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(tofpilot_m4_bench_host PRIVATE tofpilot::onboard tofpilot::onboard_cli)
tofpilot_warnings(tofpilot_m4_bench_host)
