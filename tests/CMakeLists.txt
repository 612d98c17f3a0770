# SPDX-License-Identifier: Apache-2.0
# Cross-component tests and shared test helpers (tofpilot::testing).
add_library(tofpilot_testing STATIC testing/alloc_counter.cpp testing/reference_features.cpp)
add_library(tofpilot::testing ALIAS tofpilot_testing)
target_include_directories(tofpilot_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_testing PUBLIC tofpilot::onboard)
tofpilot_warnings(tofpilot_testing)

# Running build/bin/tofpilot from tests (scratch directory, exit code, stdout, stderr).
add_library(tofpilot_testing_cli STATIC testing/cli_runner.cpp testing/process.cpp)
add_library(tofpilot::testing_cli ALIAS tofpilot_testing_cli)
target_include_directories(tofpilot_testing_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_testing_cli PUBLIC GTest::gtest)
tofpilot_warnings(tofpilot_testing_cli)

# Makes malloc/calloc/realloc calls from statically linked code count in
# tofpilot::testing::allocation_count().
function(tofpilot_count_malloc target)
  target_sources(${target} PRIVATE ${CMAKE_SOURCE_DIR}/tests/testing/malloc_wrap.cpp)
  target_link_options(${target} PRIVATE
    -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
endfunction()

# Repository-level checks.
add_test(NAME onboard_header_allowlist
         COMMAND ${CMAKE_SOURCE_DIR}/tools/check_onboard_headers.sh)
set_tests_properties(onboard_header_allowlist PROPERTIES LABELS "onboard;lint")

# The core cross-built for the Cortex-M4 and run under QEMU over every dataset frame: M4 outputs
# must equal the host's bit for bit, and the instruction counts must stay under the gate.
# TOFPILOT_M4_GATE_MEAN / _MAX hold the budget (issue #2: mean 1000, max 2000).
set(TOFPILOT_M4_GATE_MEAN 1000 CACHE STRING "m4-bench gate: mean instructions per frame")
set(TOFPILOT_M4_GATE_MAX 2000 CACHE STRING "m4-bench gate: max instructions per frame")
add_test(NAME onboard_m4_bench_gate
         COMMAND ${CMAKE_SOURCE_DIR}/tools/m4-bench --max-mean ${TOFPILOT_M4_GATE_MEAN}
                 --max-max ${TOFPILOT_M4_GATE_MAX})
set_tests_properties(onboard_m4_bench_gate PROPERTIES
  LABELS "onboard;m4"
  TIMEOUT 900
  RUN_SERIAL TRUE
  ENVIRONMENT "TOFPILOT_M4_BENCH_HOST=$<TARGET_FILE:tofpilot_m4_bench_host>")

# The same bit-exact M4-vs-host check on synthetic edge cases the flights never contain (every
# status byte, odd nb_target values, negative and boundary distances; tools/gen-synthetic-tof.py).
add_test(NAME onboard_m4_synthetic_equivalence
         COMMAND ${CMAKE_SOURCE_DIR}/tools/m4-bench
                 --frames ${CMAKE_SOURCE_DIR}/tests/data/synthetic_state_ToF.csv)
set_tests_properties(onboard_m4_synthetic_equivalence PROPERTIES
  LABELS "onboard;m4"
  TIMEOUT 600
  RUN_SERIAL TRUE
  ENVIRONMENT "TOFPILOT_M4_BENCH_HOST=$<TARGET_FILE:tofpilot_m4_bench_host>")

# A test that opens sockets: runs inside tools/netns-run (a private namespace, loopback only).
function(tofpilot_add_netns_test name labels)
  add_test(NAME ${name} COMMAND ${CMAKE_SOURCE_DIR}/tools/netns-run ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 300)
  if(TOFPILOT_SANITIZER)
    # Debian's libfastrtps frees one object through the wrong type (see idl/dds/test).
    set_tests_properties(${name} PROPERTIES ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:new_delete_type_mismatch=0")
  endif()
endfunction()

# `tofpilot avoid` over DDS against a peer playing the drones and the ground (every vendor pair).
add_executable(avoid_participant_test avoid_participant_test.cpp)
target_link_libraries(avoid_participant_test PRIVATE tofpilot::avoid_cli GTest::gtest
                      GTest::gtest_main)
target_include_directories(avoid_participant_test PRIVATE ${CMAKE_SOURCE_DIR}/idl/dds/test
                           ${CMAKE_CURRENT_SOURCE_DIR})
tofpilot_warnings(avoid_participant_test)
tofpilot_add_netns_test(tests_avoid_participant_test "dds;netns"
                        $<TARGET_FILE:avoid_participant_test>)

# A lockstep flight over DDS (simulator side + `tofpilot avoid`) against the in-process flight.
add_executable(sim_dds_equivalence_test sim_dds_equivalence_test.cpp)
target_link_libraries(sim_dds_equivalence_test PRIVATE tofpilot::avoid_cli tofpilot::sim_cli
                      GTest::gtest GTest::gtest_main)
tofpilot_warnings(sim_dds_equivalence_test)
tofpilot_add_netns_test(tests_sim_dds_equivalence_test "dds;netns;sim"
                        $<TARGET_FILE:sim_dds_equivalence_test>)

# The same over two processes (`tofpilot sim serve` + `tofpilot avoid --lockstep`), two vendors.
tofpilot_add_netns_test(tests_sim_serve_avoid_test "dds;netns;sim;cli"
                        ${CMAKE_CURRENT_SOURCE_DIR}/sim_serve_avoid_test.sh $<TARGET_FILE:tofpilot>)

# `tofpilot demo`: three processes to the end (= sim run) and Ctrl-C in the middle.
tofpilot_add_netns_test(tests_demo_test "sim;dds;netns" ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh
                        $<TARGET_FILE:tofpilot>)

# Faults with every participant a separate process, watched through a ground station.
add_executable(fault_test fault_test.cpp)
target_link_libraries(fault_test PRIVATE tofpilot::ground tofpilot::testing_cli GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(fault_test PRIVATE TOFPILOT_EXE="$<TARGET_FILE:tofpilot>")
add_dependencies(fault_test tofpilot)
tofpilot_warnings(fault_test)
tofpilot_add_netns_test(tests_fault_test "dds;netns;faults" $<TARGET_FILE:fault_test>
                        --gtest_filter=-*Within100Ms)
# The emergency stop's 100 ms is a timing bound: alone on the machine, and not under the
# sanitizers (whose slowdown is not the system's; the stop itself is covered there by
# ground_station_test).
tofpilot_add_netns_test(tests_estop_latency_test "dds;netns;faults;timing"
                        $<TARGET_FILE:fault_test> --gtest_filter=*Within100Ms)
set_tests_properties(tests_estop_latency_test PROPERTIES RUN_SERIAL TRUE)

# Swarms over DDS (10 drones in the maze, 50 in the hall): no drone-drone collision.
add_executable(swarm_test swarm_test.cpp)
target_link_libraries(swarm_test PRIVATE tofpilot::testing_cli GTest::gtest GTest::gtest_main)
target_compile_definitions(swarm_test PRIVATE TOFPILOT_EXE="$<TARGET_FILE:tofpilot>")
add_dependencies(swarm_test tofpilot)
tofpilot_warnings(swarm_test)
tofpilot_add_netns_test(tests_swarm_test "dds;netns;sim;swarm" $<TARGET_FILE:swarm_test>)

# `tofpilot bench loop` end to end, small.
tofpilot_add_netns_test(tests_bench_loop_smoke_test "dds;netns;bench"
                        ${CMAKE_CURRENT_SOURCE_DIR}/bench_loop_smoke_test.sh $<TARGET_FILE:tofpilot>)

# Several hosts: sim, avoid and ground in their own namespaces over veth links (LAN scope and
# the Fast DDS discovery server): the flight equals the loopback one.
tofpilot_add_netns_test(tests_multihost_test "dds;netns;multihost"
                        ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.sh $<TARGET_FILE:tofpilot>)

# The bridge's Crazyflie client against the simulator's emulated Crazyflie (no sockets).
add_executable(crazyflie_emulation_test crazyflie_emulation_test.cpp)
target_link_libraries(crazyflie_emulation_test PRIVATE tofpilot::bridge tofpilot::sim GTest::gtest
                      GTest::gtest_main)
tofpilot_warnings(crazyflie_emulation_test)
gtest_discover_tests(crazyflie_emulation_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "bridge;sim")

# The radio path end to end (sim --crtp-udp, bridge, avoid) against DDS-direct; the bridge's
# deadman, an absent drone, a simulator restart.
add_executable(crtp_flight_test crtp_flight_test.cpp)
target_link_libraries(crtp_flight_test PRIVATE tofpilot::dds tofpilot::testing_cli
                      nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(crtp_flight_test PRIVATE TOFPILOT_EXE="$<TARGET_FILE:tofpilot>")
add_dependencies(crtp_flight_test tofpilot)
tofpilot_warnings(crtp_flight_test)
tofpilot_add_netns_test(tests_crtp_flight_test "bridge;dds;netns" $<TARGET_FILE:crtp_flight_test>)

# `tofpilot bench bridge` end to end on both vendors (figures not judged).
foreach(vendor fastdds cyclone)
  tofpilot_add_netns_test(tests_bench_bridge_smoke_${vendor} "bench;bridge;netns"
                          ${CMAKE_CURRENT_SOURCE_DIR}/bench_bridge_smoke_test.sh
                          $<TARGET_FILE:tofpilot> ${vendor})
endforeach()

# Our MCAP files read by @mcap/core and decoded by @foxglove/omgidl-serialization, and a file
# of @mcap/core's writer read and replayed by us (tools/setup-test-tools installs them).
add_executable(mcap_interop_test mcap_interop_test.cpp)
target_link_libraries(mcap_interop_test PRIVATE tofpilot::ground tofpilot::testing_cli
                      nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_include_directories(mcap_interop_test PRIVATE ${CMAKE_SOURCE_DIR}/idl/dds/test)
target_compile_definitions(mcap_interop_test PRIVATE
  TOFPILOT_MCAP_TOOLS_DIR="${CMAKE_SOURCE_DIR}/.cache/mcap_tools"
  TOFPILOT_IDL_DIR="${CMAKE_SOURCE_DIR}/idl/tofpilot/msg")
tofpilot_warnings(mcap_interop_test)
tofpilot_add_netns_test(tests_mcap_interop_test "ground;mcap;netns" $<TARGET_FILE:mcap_interop_test>)

# tofpilot record / replay / inspect end to end, as separate processes on both vendors.
add_executable(record_replay_test record_replay_test.cpp)
target_link_libraries(record_replay_test PRIVATE tofpilot::ground tofpilot::testing_cli
                      nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(record_replay_test PRIVATE TOFPILOT_EXE="$<TARGET_FILE:tofpilot>"
  TOFPILOT_MCAP_TOOLS_DIR="${CMAKE_SOURCE_DIR}/.cache/mcap_tools")
add_dependencies(record_replay_test tofpilot)
tofpilot_warnings(record_replay_test)
tofpilot_add_netns_test(tests_record_replay_test "ground;mcap;netns" $<TARGET_FILE:record_replay_test>)

# The flight dataset imported, replayed over DDS into `tofpilot avoid`: the golden decisions.
add_executable(dataset_replay_test dataset_replay_test.cpp)
target_link_libraries(dataset_replay_test PRIVATE tofpilot::ground tofpilot::testing_cli
                      nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(dataset_replay_test PRIVATE TOFPILOT_EXE="$<TARGET_FILE:tofpilot>"
  TOFPILOT_SHARED_DIR="${TOFPILOT_SHARED_DIR}")
add_dependencies(dataset_replay_test tofpilot)
tofpilot_warnings(dataset_replay_test)
tofpilot_add_netns_test(tests_dataset_replay_test "ground;mcap;dataset;netns" $<TARGET_FILE:dataset_replay_test>)

# The recorder under a 100-drone swarm for 60 s: zero samples lost (label `load`: run alone in
# the ci preset, not under the sanitizers).
tofpilot_add_netns_test(tests_record_load_test "ground;mcap;load;netns"
                        ${CMAKE_CURRENT_SOURCE_DIR}/record_load_test.sh $<TARGET_FILE:tofpilot>)
set_tests_properties(tests_record_load_test PROPERTIES RUN_SERIAL TRUE TIMEOUT 240)
