# SPDX-License-Identifier: Apache-2.0
# tofpilot::onboard_service: the core as a multi-drone service over the IDL messages (host
# only): `tofpilot avoid` and the simulator's in-process controller both run it.
add_library(tofpilot_onboard_service STATIC avoid_service.cpp)
add_library(tofpilot::onboard_service ALIAS tofpilot_onboard_service)
target_include_directories(tofpilot_onboard_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tofpilot_onboard_service PUBLIC tofpilot::onboard tofpilot::idl)
tofpilot_warnings(tofpilot_onboard_service)
