# SPDX-License-Identifier: Apache-2.0
# Wire formats shared by the bridge, the drone app and the emulated Crazyflie.
#   tofpilot::protocol            the CRTP codec and commands, ToF frames on the app channel
#                                 (docs/crtp-tof-framing.md): drone-side code, built for the
#                                 Cortex-M4 too (no heap, no exceptions)
#   tofpilot::crazyflie_protocol  the Crazyflie's TOC, log and parameter protocols (host)
add_library(tofpilot_protocol STATIC src/crtp.cpp src/tof_framing.cpp)
add_library(tofpilot::protocol ALIAS tofpilot_protocol)
target_include_directories(tofpilot_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tofpilot_protocol PUBLIC cxx_std_20)
tofpilot_drone_code(tofpilot_protocol)
tofpilot_warnings(tofpilot_protocol)

if(TOFPILOT_ONBOARD_ONLY)
  return()
endif()

add_library(tofpilot_crazyflie_protocol STATIC src/crazyflie_protocol.cpp)
add_library(tofpilot::crazyflie_protocol ALIAS tofpilot_crazyflie_protocol)
target_link_libraries(tofpilot_crazyflie_protocol PUBLIC tofpilot::protocol)
tofpilot_warnings(tofpilot_crazyflie_protocol)

if(TOFPILOT_BUILD_TESTING)
  tofpilot_add_test(SRC test/crtp_test.cpp LINKLIBS tofpilot::protocol)
  tofpilot_add_test(SRC test/tof_framing_test.cpp LINKLIBS tofpilot::protocol)
  tofpilot_add_test(SRC test/crazyflie_protocol_test.cpp LINKLIBS tofpilot::crazyflie_protocol)
endif()
# Drone-sent packet streams through the decoder and the ToF reassembler (hand-made seeds,
# tests/data/crtp_seeds/README.md).
tofpilot_add_fuzzer(SRC fuzz/crtp_fuzzer.cpp LINKLIBS tofpilot::protocol
                    SEEDS tests/data/crtp_seeds MAX_LEN 4096)
