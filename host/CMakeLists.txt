# SPDX-License-Identifier: Apache-2.0
# tofpilot::host — the plumbing every host command shares: stop signals, exit codes, number
# formatting, whole-file read and write, child processes. No tofpilot dependencies.
add_library(tofpilot_host STATIC src/child_process.cpp src/format.cpp src/signals.cpp)
add_library(tofpilot::host ALIAS tofpilot_host)
target_include_directories(tofpilot_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tofpilot_host PUBLIC cxx_std_20)
tofpilot_warnings(tofpilot_host)

# tofpilot::host_cli — the number check every numeric command-line option gets (header only,
# on CLI11; for the apps/ of components, never for libraries).
add_library(tofpilot_host_cli INTERFACE)
add_library(tofpilot::host_cli ALIAS tofpilot_host_cli)
target_include_directories(tofpilot_host_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/apps/include)
target_link_libraries(tofpilot_host_cli INTERFACE CLI11::CLI11)

if(TOFPILOT_BUILD_TESTING)
  tofpilot_add_test(SRC test/host_test.cpp LINKLIBS tofpilot::host)
endif()
