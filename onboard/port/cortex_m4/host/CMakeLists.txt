# SPDX-License-Identifier: Apache-2.0
# Host converter of tools/m4-bench: dataset CSV -> frames.bin + the host core's decisions,
# and comparison of the Cortex-M4 decisions with them. Host builds only.
add_executable(tofpilot_m4_bench_host m4_bench_host.cpp)
target_include_directories(tofpilot_m4_bench_host PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(tofpilot_m4_bench_host PRIVATE tofpilot::onboard tofpilot::dataset tofpilot::host)
tofpilot_warnings(tofpilot_m4_bench_host)

if(TOFPILOT_BUILD_TESTING)
  # The core cross-built for the Cortex-M4 and run under QEMU over every dataset frame: M4
  # outputs must equal the host's bit for bit, and the instruction counts must stay under the
  # gate. TOFPILOT_M4_GATE_MEAN / _MAX hold the budget (issue #2: mean 1000, max 2000).
  set(TOFPILOT_M4_GATE_MEAN 1000 CACHE STRING "m4-bench gate: mean instructions per frame")
  set(TOFPILOT_M4_GATE_MAX 2000 CACHE STRING "m4-bench gate: max instructions per frame")
  tofpilot_add_test(NAME onboard_m4_bench_gate COMMAND ${PROJECT_SOURCE_DIR}/tools/m4-bench
                    ARGS --max-mean ${TOFPILOT_M4_GATE_MEAN} --max-max ${TOFPILOT_M4_GATE_MAX}
                    LABELS m4 SERIAL TIMEOUT 900)
  # The same bit-exact M4-vs-host check on synthetic edge cases the flights never contain
  # (every status byte, odd nb_target values, negative and boundary distances;
  # tools/gen-synthetic-tof.py).
  tofpilot_add_test(NAME onboard_m4_synthetic_equivalence
                    COMMAND ${PROJECT_SOURCE_DIR}/tools/m4-bench
                    ARGS --frames ${PROJECT_SOURCE_DIR}/tests/data/synthetic_state_ToF.csv
                    LABELS m4 SERIAL TIMEOUT 600)
  # The tofpilot policy, fed each record's state estimate: frame-exact between the host and the
  # M4 on every dataset frame. No gate yet: it costs about 17,000 instructions a frame against
  # issue 16's 5,000 (docs/onboard.md).
  tofpilot_add_test(NAME onboard_m4_tofpilot_equivalence
                    COMMAND ${PROJECT_SOURCE_DIR}/tools/m4-bench ARGS --policy tofpilot
                    LABELS m4 SERIAL TIMEOUT 900)
  set_tests_properties(onboard_m4_bench_gate onboard_m4_synthetic_equivalence
                       onboard_m4_tofpilot_equivalence PROPERTIES
    ENVIRONMENT "TOFPILOT_M4_BENCH_HOST=$<TARGET_FILE:tofpilot_m4_bench_host>")
endif()
