# SPDX-License-Identifier: Apache-2.0
# Test support (tofpilot::testing) and the tests that cross components: every participant a
# separate process or several components in one, checks of the repository's layout.

if(NOT TOFPILOT_BUILD_TESTING)
  return()
endif()

# Test helpers: the allocation counter, running `tofpilot` and child processes with a log,
# SVG checks, eventually().
add_library(tofpilot_testing STATIC testing/alloc_counter.cpp testing/cli_runner.cpp
            testing/process.cpp testing/svg_check.cpp)
add_library(tofpilot::testing ALIAS tofpilot_testing)
target_include_directories(tofpilot_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_testing PUBLIC tofpilot::host GTest::gtest)
tofpilot_warnings(tofpilot_testing)

# ---- the repository ---------------------------------------------------------------------------

# Every file compiled for the drone includes only allowed standard headers.
tofpilot_add_test(NAME onboard_header_allowlist
                  COMMAND ${PROJECT_SOURCE_DIR}/tools/check_onboard_headers.sh
                  ARGS ${CMAKE_BINARY_DIR}/drone_code.txt ${CMAKE_CXX_COMPILER}
                  LABELS onboard lint TIMEOUT 120)
# The build links only as tools/link_graph.txt allows, docs/architecture.md shows that graph,
# and the components form no cycle (a fresh configure, read through `cmake --graphviz`).
tofpilot_add_test(NAME repo_link_graph COMMAND ${PROJECT_SOURCE_DIR}/tools/check-link-graph
                  LABELS lint TIMEOUT 120)
# ... and both checks fail when they should (a missing or forbidden link, a heap header).
tofpilot_add_test(SCRIPT layout_checks_test.sh ARGS ${CMAKE_CXX_COMPILER} LABELS lint TIMEOUT 180)

# ---- several components, in one process -------------------------------------------------------

# `tofpilot avoid`'s participant over DDS against a peer playing the drones and the ground
# (every vendor pair).
tofpilot_add_test(SRC avoid_participant_test.cpp
                  LINKLIBS tofpilot::avoid_participant tofpilot::dds_testing LABELS dds NETNS)
# A lockstep flight over DDS (the simulator's transport + the avoid participant) against the
# in-process flight.
tofpilot_add_test(SRC sim_dds_equivalence_test.cpp
                  LINKLIBS tofpilot::sim_transport tofpilot::avoid_participant
                  LABELS dds sim NETNS)
# Our MCAP files read by @mcap/core and decoded by @foxglove/omgidl-serialization, and a file
# of @mcap/core's writer read and replayed by us (tools/setup-test-tools installs them).
tofpilot_add_test(SRC mcap_interop_test.cpp
                  LINKLIBS tofpilot::ground tofpilot::testing tofpilot::dds_testing
                           nlohmann_json::nlohmann_json
                  LABELS ground mcap NETNS)
target_compile_definitions(tests_mcap_interop_test PRIVATE
  TOFPILOT_MCAP_TOOLS_DIR="${PROJECT_SOURCE_DIR}/.cache/mcap_tools"
  TOFPILOT_IDL_DIR="${PROJECT_SOURCE_DIR}/idl/tofpilot/msg")

# ---- every participant a separate process -----------------------------------------------------

# The same lockstep flight over two processes (`tofpilot sim serve` + `tofpilot avoid
# --lockstep`), two vendors.
tofpilot_add_test(SCRIPT sim_serve_avoid_test.sh ARGS $<TARGET_FILE:tofpilot>
                  LABELS dds sim cli NETNS)
# `tofpilot demo`: three processes to the end (= sim run) and Ctrl-C in the middle.
tofpilot_add_test(SCRIPT demo_test.sh ARGS $<TARGET_FILE:tofpilot> LABELS sim dds NETNS)
# Network safety: every participant kind, default scope, lists only loopback sockets (ss).
foreach(vendor fastdds cyclone)
  tofpilot_add_test(SCRIPT loopback_sockets_test.sh NAME tests_loopback_sockets_${vendor}
                    ARGS $<TARGET_FILE:tofpilot> ${vendor}
                         ${TOFPILOT_SHARED_DIR}/datasets/matrix_tof/Object/O4
                    LABELS dds network NETNS)
endforeach()
# 40 participants on one host and domain (more than the old 32 loopback slots), both vendors.
tofpilot_add_test(SCRIPT many_participants_test.sh ARGS $<TARGET_FILE:tofpilot>
                  LABELS dds network NETNS TIMEOUT 200)
# Faults with every participant a separate process, watched through a ground station.
tofpilot_add_test(SRC fault_test.cpp LINKLIBS tofpilot::ground tofpilot::testing USES_CLI
                  ARGS --gtest_filter=-*Within100Ms* LABELS dds faults NETNS)
# The emergency stop's 100 ms is a timing bound: alone on the machine, and not under the
# sanitizers (whose slowdown is not the system's; the stop itself is covered there by
# ground_station_test).
tofpilot_add_test(SRC fault_test.cpp NAME tests_estop_latency_test USES_CLI
                  ARGS --gtest_filter=*Within100Ms* LABELS dds faults timing NETNS SERIAL)
# Swarms over DDS (10 drones in the maze, 50 in the hall): no drone-drone collision.
tofpilot_add_test(SRC swarm_test.cpp LINKLIBS tofpilot::testing nlohmann_json::nlohmann_json USES_CLI
                  ARGS --gtest_filter=-*FullFlights*:DemoSwarm* LABELS dds sim swarm NETNS)
# Whole flights over 3 worlds x 3 seeds, and the README demo over 2 seeds (label `validation`:
# statistics of whole flights, kept out of the sanitizer run, where they take over 10 minutes).
tofpilot_add_test(SRC swarm_test.cpp NAME tests_swarm_full_flights_test USES_CLI
                  ARGS --gtest_filter=*FullFlights*:DemoSwarm* LABELS dds sim swarm validation
                  NETNS)
# `tofpilot bench loop` end to end, small.
tofpilot_add_test(SCRIPT bench_loop_smoke_test.sh ARGS $<TARGET_FILE:tofpilot>
                  LABELS dds bench NETNS)
# Several hosts: sim, avoid and ground in their own namespaces over veth links (LAN scope and
# the Fast DDS discovery server): the flight equals the loopback one.
tofpilot_add_test(SCRIPT multihost_test.sh ARGS $<TARGET_FILE:tofpilot>
                  LABELS dds multihost NETNS)
# The radio path end to end (sim --crtp-udp, bridge, avoid) against DDS-direct; the bridge's
# deadman, an absent drone, a simulator restart.
tofpilot_add_test(SRC crtp_flight_test.cpp
                  LINKLIBS tofpilot::dds tofpilot::ground tofpilot::testing nlohmann_json::nlohmann_json
                  USES_CLI LABELS bridge dds NETNS)
# `tofpilot bench bridge` end to end on both vendors (figures not judged).
foreach(vendor fastdds cyclone)
  tofpilot_add_test(SCRIPT bench_bridge_smoke_test.sh NAME tests_bench_bridge_smoke_${vendor}
                    ARGS $<TARGET_FILE:tofpilot> ${vendor} LABELS bench bridge NETNS)
endforeach()
# tofpilot record / replay / inspect end to end, as separate processes on both vendors.
tofpilot_add_test(SRC record_replay_test.cpp
                  LINKLIBS tofpilot::ground tofpilot::testing nlohmann_json::nlohmann_json
                  USES_CLI LABELS ground mcap NETNS)
target_compile_definitions(tests_record_replay_test PRIVATE
  TOFPILOT_MCAP_TOOLS_DIR="${PROJECT_SOURCE_DIR}/.cache/mcap_tools")
# The flight dataset imported, replayed over DDS into `tofpilot avoid`: the golden decisions.
# Alone (SERIAL): it expects every frame of best-effort topics at 10x real time, which a
# saturated machine does not guarantee (one lost decision of 938 seen once beside other tests).
tofpilot_add_test(SRC dataset_replay_test.cpp
                  LINKLIBS tofpilot::ground tofpilot::onboard tofpilot::testing
                           nlohmann_json::nlohmann_json
                  USES_CLI LABELS ground mcap dataset NETNS SERIAL)
# The recorder under a 100-drone swarm for 60 s: zero samples lost (label `load`: run alone in
# the ci preset, not under the sanitizers).
tofpilot_add_test(SCRIPT record_load_test.sh ARGS $<TARGET_FILE:tofpilot>
                  LABELS ground mcap load NETNS SERIAL TIMEOUT 240)

# DDS Security in the layer, per vendor: no credentials, roles, drones, ground commands,
# strangers, revoked and expired identities (docs/security.md).
tofpilot_add_test(SRC security_test.cpp
                  LINKLIBS tofpilot::dds tofpilot::security tofpilot::testing
                  LABELS dds security NETNS TIMEOUT 300)
# A rogue's command flood cannot change a secured flight (both vendors); unsecured it does.
tofpilot_add_test(SCRIPT security_flight_test.sh ARGS $<TARGET_FILE:tofpilot>
                  LABELS dds security cli NETNS TIMEOUT 300)
# The same guarantees between separate processes, one identity each, on both vendors; bad
# identities and a keystore of the other vendor refused at start.
tofpilot_add_test(SCRIPT security_process_test.sh ARGS $<TARGET_FILE:tofpilot>
                  LABELS dds security cli NETNS TIMEOUT 300)
# A raw capture on lo of a secured flow shows no value, topic or type in plaintext (a plain flow
# shows all three), both vendors.
tofpilot_add_test(SRC security_capture_test.cpp LINKLIBS tofpilot::security tofpilot::testing
                  LABELS dds security NETNS USES_CLI TIMEOUT 120)
