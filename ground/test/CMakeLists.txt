# SPDX-License-Identifier: Apache-2.0
add_executable(ground_station_test station_test.cpp)
target_link_libraries(ground_station_test PRIVATE tofpilot::ground GTest::gtest GTest::gtest_main)
target_include_directories(ground_station_test PRIVATE ${CMAKE_SOURCE_DIR}/idl/dds/test
                           ${CMAKE_SOURCE_DIR}/tests)
tofpilot_warnings(ground_station_test)
tofpilot_add_netns_test(ground_station_test "ground;dds;netns" $<TARGET_FILE:ground_station_test>)

tofpilot_add_gtest(SRC mcap_test.cpp LINKLIBS tofpilot::ground)
