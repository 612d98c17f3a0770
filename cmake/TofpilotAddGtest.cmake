# SPDX-License-Identifier: Apache-2.0
# tofpilot_add_gtest(SRC x_test.cpp LINKLIBS ... [LABELS ...])
# Builds <component>_x_test from <component>/test/x_test.cpp and registers it with CTest.
include(GoogleTest)
function(tofpilot_add_gtest)
  cmake_parse_arguments(ARG "" "SRC" "LINKLIBS;LABELS" ${ARGN})
  get_filename_component(stem ${ARG_SRC} NAME_WE)
  get_filename_component(comp_dir ${CMAKE_CURRENT_SOURCE_DIR} DIRECTORY)
  get_filename_component(comp ${comp_dir} NAME)
  set(name ${comp}_${stem})
  add_executable(${name} ${ARG_SRC})
  target_link_libraries(${name} PRIVATE ${ARG_LINKLIBS} GTest::gtest GTest::gtest_main)
  tofpilot_warnings(${name})
  target_compile_definitions(${name} PRIVATE
    TOFPILOT_SHARED_DIR="${TOFPILOT_SHARED_DIR}"
    TOFPILOT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_LIST ${name}_TESTS)
  # Labels are set after discovery from the discovered list: passed through
  # gtest_discover_tests' PROPERTIES, a list loses every label after the first.
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labels_file}
       "if(${name}_TESTS)\n"
       "  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${comp};${ARG_LABELS}\")\n"
       "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()
