# SPDX-License-Identifier: Apache-2.0
# libFuzzer target for drone-sent CRTP data (clang, TOFPILOT_BUILD_FUZZERS=ON; preset `fuzz`).
add_executable(bridge_crtp_fuzzer crtp_fuzzer.cpp)
target_compile_options(bridge_crtp_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(bridge_crtp_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_libraries(bridge_crtp_fuzzer PRIVATE tofpilot::bridge)
tofpilot_warnings(bridge_crtp_fuzzer)

add_executable(bridge_crazyflie_client_fuzzer crazyflie_client_fuzzer.cpp)
target_compile_options(bridge_crazyflie_client_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(bridge_crazyflie_client_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_libraries(bridge_crazyflie_client_fuzzer PRIVATE tofpilot::bridge)
tofpilot_warnings(bridge_crazyflie_client_fuzzer)
