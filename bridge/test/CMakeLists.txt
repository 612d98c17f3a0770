# SPDX-License-Identifier: Apache-2.0
foreach(t crtp_test tof_framing_test radio_link_test crazyflie_protocol_test bridge_config_test)
  tofpilot_add_gtest(SRC ${t}.cpp LINKLIBS tofpilot::bridge LABELS bridge)
endforeach()

# The UDP link opens sockets: one CTest test inside tools/netns-run.
add_executable(bridge_link_test link_test.cpp)
target_link_libraries(bridge_link_test PRIVATE tofpilot::bridge GTest::gtest GTest::gtest_main)
tofpilot_warnings(bridge_link_test)
tofpilot_add_netns_test(bridge_link_test "bridge;netns" $<TARGET_FILE:bridge_link_test>)

tofpilot_add_gtest(SRC bridge_cli_test.cpp LINKLIBS tofpilot::testing_cli LABELS cli)
add_dependencies(bridge_bridge_cli_test tofpilot)
