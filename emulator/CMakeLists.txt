# SPDX-License-Identifier: Apache-2.0
# tofpilot::emulator — the firmware side of a Crazyflie at the CRTP level around a drone's
# state (version, TOCs, log blocks, parameters, setpoints, the high-level commander, the
# supervisor, the link watchdog, ToF frames on the app channel). Packets in, packets and
# commands out; no sockets. `sim serve --crtp-udp` puts it on UDP, `bench bridge` drives it.
add_library(tofpilot_emulator STATIC src/emulated_crazyflie.cpp)
add_library(tofpilot::emulator ALIAS tofpilot_emulator)
target_include_directories(tofpilot_emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tofpilot_emulator PUBLIC tofpilot::protocol tofpilot::crazyflie_protocol
                      tofpilot::idl)
tofpilot_warnings(tofpilot_emulator)
