# SPDX-License-Identifier: Apache-2.0
# Debian's libfastrtps 2.9 frees its StatisticsReaderImpl through the wrong type (inside the
# library, on every DataReader deletion); under the sanitizers only that check is turned off.
set(TOFPILOT_DDS_ASAN_OPTIONS "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:new_delete_type_mismatch=0")

# DDS tests open sockets: each binary runs as one CTest test inside tools/netns-run.
function(tofpilot_add_dds_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE tofpilot::dds GTest::gtest GTest::gtest_main)
  tofpilot_warnings(${name})
  add_test(NAME dds_${name} COMMAND ${CMAKE_SOURCE_DIR}/tools/netns-run $<TARGET_FILE:${name}>)
  set_tests_properties(dds_${name} PROPERTIES LABELS "dds;netns" TIMEOUT 300)
  if(TOFPILOT_SANITIZER)
    set_tests_properties(dds_${name} PROPERTIES ENVIRONMENT "${TOFPILOT_DDS_ASAN_OPTIONS}")
  endif()
endfunction()
tofpilot_add_dds_test(interop_test)
tofpilot_add_dds_test(qos_test)
# No sockets: an ordinary unit test.
tofpilot_add_gtest(SRC validation_test.cpp LINKLIBS tofpilot::dds)
tofpilot_add_dds_test(topic_cli_test)
target_link_libraries(topic_cli_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(topic_cli_test PRIVATE TOFPILOT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(topic_cli_test tofpilot)
add_test(NAME dds_discovery_server_test
         COMMAND ${CMAKE_SOURCE_DIR}/tools/netns-run ${CMAKE_CURRENT_SOURCE_DIR}/discovery_server_test.sh
                 $<TARGET_FILE:tofpilot> ${CMAKE_SOURCE_DIR}/docs/examples/discovery_server_client.xml)
set_tests_properties(dds_discovery_server_test PROPERTIES LABELS "dds;netns" TIMEOUT 120
                     WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
if(TOFPILOT_SANITIZER)
  set_tests_properties(dds_discovery_server_test PROPERTIES ENVIRONMENT "${TOFPILOT_DDS_ASAN_OPTIONS}")
endif()
add_test(NAME dds_bench_smoke_test
         COMMAND ${CMAKE_SOURCE_DIR}/tools/netns-run ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke_test.sh
                 $<TARGET_FILE:tofpilot>)
set_tests_properties(dds_bench_smoke_test PROPERTIES LABELS "dds;netns" TIMEOUT 120)
if(TOFPILOT_SANITIZER)
  set_tests_properties(dds_bench_smoke_test PROPERTIES ENVIRONMENT "${TOFPILOT_DDS_ASAN_OPTIONS}")
endif()
