# SPDX-License-Identifier: Apache-2.0
add_executable(onboard_core_bench core_bench.cpp)
target_link_libraries(onboard_core_bench PRIVATE tofpilot::onboard_cli tofpilot::testing
                      benchmark::benchmark)
target_compile_definitions(onboard_core_bench PRIVATE TOFPILOT_SHARED_DIR="${TOFPILOT_SHARED_DIR}")
tofpilot_warnings(onboard_core_bench)
