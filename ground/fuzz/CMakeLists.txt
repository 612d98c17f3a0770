# SPDX-License-Identifier: Apache-2.0
# libFuzzer target for MCAP files (clang, TOFPILOT_BUILD_FUZZERS=ON; preset `fuzz`).
add_executable(ground_mcap_fuzzer mcap_fuzzer.cpp)
target_compile_options(ground_mcap_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(ground_mcap_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_libraries(ground_mcap_fuzzer PRIVATE tofpilot::ground)
tofpilot_warnings(ground_mcap_fuzzer)
