# SPDX-License-Identifier: Apache-2.0
# The Crazyflie bridge ([docs/bridge.md](../docs/bridge.md)).
#   tofpilot::bridge      links by URI (Crazyradio PA over libusb, UDP), the Crazyflie client
#                         (connect, TOC cache, log blocks, parameters, commands), DroneBridge
#                         and crazyflies.yaml; no DDS
#   tofpilot::bridge_cli  `tofpilot bridge`, `tofpilot bench bridge` (against the emulated
#                         Crazyflie)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

add_library(tofpilot_bridge STATIC
  src/link_uri.cpp src/udp_link.cpp src/crazyradio.cpp src/crazyflie_client.cpp
  src/bridge_config.cpp src/drone_bridge.cpp src/libusb_bus.cpp)
add_library(tofpilot::bridge ALIAS tofpilot_bridge)
target_include_directories(tofpilot_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tofpilot_bridge PUBLIC cxx_std_20)
target_link_libraries(tofpilot_bridge
                      PUBLIC tofpilot::protocol tofpilot::crazyflie_protocol tofpilot::idl tofpilot::host
                      PRIVATE PkgConfig::LIBUSB nlohmann_json::nlohmann_json yaml-cpp)
tofpilot_warnings(tofpilot_bridge)

add_library(tofpilot_bridge_cli STATIC apps/bridge_command.cpp apps/bench_bridge.cpp)
add_library(tofpilot::bridge_cli ALIAS tofpilot_bridge_cli)
target_include_directories(tofpilot_bridge_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps/include)
target_link_libraries(tofpilot_bridge_cli PRIVATE tofpilot::bridge tofpilot::dds_options
                      tofpilot::emulator tofpilot::host CLI11::CLI11)
tofpilot_warnings(tofpilot_bridge_cli)

if(TOFPILOT_BUILD_TESTING)
  foreach(t radio_link_test bridge_config_test)
    tofpilot_add_test(SRC test/${t}.cpp LINKLIBS tofpilot::bridge)
  endforeach()
  # The UDP link opens sockets.
  tofpilot_add_test(SRC test/link_test.cpp LINKLIBS tofpilot::bridge NETNS)
  # The Crazyflie client against the emulated Crazyflie, in memory (no sockets).
  tofpilot_add_test(SRC test/crazyflie_emulation_test.cpp
                    LINKLIBS tofpilot::bridge tofpilot::emulator)
  tofpilot_add_test(SRC test/bridge_cli_test.cpp LINKLIBS tofpilot::testing LABELS cli USES_CLI)
endif()
# Arbitrary drone replies to the client: the connect sequence, telemetry, ToF, console, and
# every TOC, log and parameter parser (seeds: tests/data/crazyflie_seeds/README.md).
tofpilot_add_fuzzer(SRC fuzz/crazyflie_client_fuzzer.cpp LINKLIBS tofpilot::bridge
                    SEEDS tests/data/crazyflie_seeds MAX_LEN 4096)
