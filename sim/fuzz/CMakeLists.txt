# SPDX-License-Identifier: Apache-2.0
# libFuzzer target for world files (clang, TOFPILOT_BUILD_FUZZERS=ON; preset `fuzz`).
add_executable(sim_world_fuzzer world_fuzzer.cpp)
target_compile_options(sim_world_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_options(sim_world_fuzzer PRIVATE -fsanitize=fuzzer)
target_link_libraries(sim_world_fuzzer PRIVATE tofpilot::sim)
tofpilot_warnings(sim_world_fuzzer)
