# SPDX-License-Identifier: Apache-2.0
add_executable(onboard_core_bench core_bench.cpp)
tofpilot_test_code(onboard_core_bench)
target_link_libraries(onboard_core_bench PRIVATE tofpilot::dataset tofpilot_onboard_reference
                      benchmark::benchmark)
target_compile_definitions(onboard_core_bench PRIVATE TOFPILOT_SHARED_DIR="${TOFPILOT_SHARED_DIR}")
tofpilot_warnings(onboard_core_bench)
