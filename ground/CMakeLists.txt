# SPDX-License-Identifier: Apache-2.0
# tofpilot::ground — the ground station (monitor and commands); `tofpilot ground` in apps/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOFPILOT_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(TOFPILOT_LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)

add_library(tofpilot_ground STATIC src/station.cpp src/mcap_writer.cpp src/mcap_reader.cpp
            src/recording.cpp)
add_library(tofpilot::ground ALIAS tofpilot_ground)
target_include_directories(tofpilot_ground PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tofpilot_ground PUBLIC tofpilot::dds tofpilot::idl
                      PRIVATE PkgConfig::TOFPILOT_ZSTD PkgConfig::TOFPILOT_LZ4 ZLIB::ZLIB)
tofpilot_warnings(tofpilot_ground)

add_library(tofpilot_ground_cli STATIC apps/ground_command.cpp apps/recording_command.cpp
            apps/dataset_import.cpp apps/avoid_replay.cpp apps/plot_command.cpp
            apps/bench_record.cpp)
add_library(tofpilot::ground_cli ALIAS tofpilot_ground_cli)
target_include_directories(tofpilot_ground_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(tofpilot_ground_cli PUBLIC tofpilot::ground CLI11::CLI11 tofpilot::onboard_cli
                      tofpilot::onboard_service tofpilot::sim tofpilot::sim_cli
                      PRIVATE nlohmann_json::nlohmann_json)
tofpilot_warnings(tofpilot_ground_cli)

if(TOFPILOT_BUILD_TESTING)
  add_subdirectory(test)
endif()
