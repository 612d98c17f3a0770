# SPDX-License-Identifier: Apache-2.0
# tofpilot::bridge — the Crazyflie bridge: CRTP codec, commands, the app-channel ToF framing,
# links (Crazyradio PA over libusb, UDP).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

add_library(tofpilot_bridge STATIC
  src/crtp.cpp src/tof_framing.cpp src/crazyflie_protocol.cpp src/link_uri.cpp src/udp_link.cpp
  src/crazyradio.cpp src/crazyflie_client.cpp src/bridge_config.cpp src/drone_bridge.cpp
  src/libusb_bus.cpp)
add_library(tofpilot::bridge ALIAS tofpilot_bridge)
target_include_directories(tofpilot_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tofpilot_bridge PUBLIC cxx_std_20)
target_link_libraries(tofpilot_bridge PUBLIC tofpilot::idl
                      PRIVATE PkgConfig::LIBUSB nlohmann_json::nlohmann_json yaml-cpp)
tofpilot_warnings(tofpilot_bridge)

add_library(tofpilot_bridge_cli STATIC apps/bridge_command.cpp apps/bench_bridge.cpp)
add_library(tofpilot::bridge_cli ALIAS tofpilot_bridge_cli)
target_include_directories(tofpilot_bridge_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(tofpilot_bridge_cli PUBLIC tofpilot::bridge tofpilot::dds CLI11::CLI11
                      PRIVATE tofpilot::sim)  # the bench's drone is the emulated Crazyflie
tofpilot_warnings(tofpilot_bridge_cli)

if(TOFPILOT_BUILD_TESTING)
  add_subdirectory(test)
endif()
