# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets (clang, TOFPILOT_BUILD_FUZZERS=ON; preset `fuzz`).
add_executable(onboard_tof_csv_fuzzer tof_csv_fuzzer.cpp)
target_compile_options(onboard_tof_csv_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(onboard_tof_csv_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_libraries(onboard_tof_csv_fuzzer PRIVATE tofpilot::onboard_cli)
tofpilot_warnings(onboard_tof_csv_fuzzer)
