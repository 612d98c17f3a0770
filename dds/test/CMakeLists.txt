# SPDX-License-Identifier: Apache-2.0
# Helpers of the cross-vendor tests (here and in other components): the four vendor pairs and
# values at the limits of every message type.
add_library(tofpilot_dds_testing INTERFACE)
add_library(tofpilot::dds_testing ALIAS tofpilot_dds_testing)
target_include_directories(tofpilot_dds_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_dds_testing INTERFACE tofpilot::dds GTest::gtest)

# DDS tests open sockets: each binary runs as one CTest test inside tools/netns-run.
tofpilot_add_test(SRC interop_test.cpp LINKLIBS tofpilot::dds tofpilot::dds_testing NETNS)
tofpilot_add_test(SRC qos_test.cpp LINKLIBS tofpilot::dds tofpilot::dds_testing NETNS)
# No sockets: an ordinary unit test.
tofpilot_add_test(SRC validation_test.cpp LINKLIBS tofpilot::dds)
tofpilot_add_test(SRC topic_cli_test.cpp LINKLIBS tofpilot::dds nlohmann_json::nlohmann_json
                  NETNS USES_CLI)
tofpilot_add_test(SCRIPT discovery_server_test.sh NETNS TIMEOUT 120
                  ARGS $<TARGET_FILE:tofpilot>
                       ${PROJECT_SOURCE_DIR}/docs/examples/discovery_server_client.xml)
tofpilot_add_test(SCRIPT bench_smoke_test.sh NETNS TIMEOUT 120 ARGS $<TARGET_FILE:tofpilot>)
