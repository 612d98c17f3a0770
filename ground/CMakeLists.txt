# SPDX-License-Identifier: Apache-2.0
# The ground station ([docs/recording.md](../docs/recording.md) for the files).
#   tofpilot::ground      GroundStation (every drone's latest state, link health, alerts,
#                         commands confirmed by the drone's state), the MCAP writer and
#                         recovering reader, Recorder and replay()
#   tofpilot::ground_cli  `tofpilot ground monitor/takeoff/land/estop`, `tofpilot record /
#                         replay / inspect / plot / import-dataset`, `tofpilot bench record`
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOFPILOT_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(TOFPILOT_LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)

add_library(tofpilot_ground STATIC src/station.cpp src/mcap_writer.cpp src/mcap_reader.cpp
            src/recording.cpp)
add_library(tofpilot::ground ALIAS tofpilot_ground)
target_include_directories(tofpilot_ground PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tofpilot_ground PUBLIC tofpilot::dds tofpilot::idl tofpilot::host
                      PRIVATE PkgConfig::TOFPILOT_ZSTD PkgConfig::TOFPILOT_LZ4 ZLIB::ZLIB)
tofpilot_warnings(tofpilot_ground)

add_library(tofpilot_ground_cli STATIC apps/ground_command.cpp apps/recording_cli.cpp apps/record_command.cpp
            apps/replay_command.cpp apps/import_command.cpp apps/inspect_command.cpp
            apps/dataset_import.cpp apps/avoid_replay.cpp apps/plot_command.cpp
            apps/bench_record.cpp)
add_library(tofpilot::ground_cli ALIAS tofpilot_ground_cli)
target_include_directories(tofpilot_ground_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps/include)
target_link_libraries(tofpilot_ground_cli PRIVATE tofpilot::ground tofpilot::avoid
                      tofpilot::dataset tofpilot::world tofpilot::svg tofpilot::dds_options
                      tofpilot::host CLI11::CLI11 nlohmann_json::nlohmann_json)
tofpilot_warnings(tofpilot_ground_cli)

if(TOFPILOT_BUILD_TESTING)
  # The ground station on every vendor pair (sockets).
  tofpilot_add_test(SRC test/station_test.cpp
                    LINKLIBS tofpilot::ground tofpilot::dds_testing tofpilot::testing
                    LABELS dds NETNS)
  tofpilot_add_test(SRC test/mcap_test.cpp LINKLIBS tofpilot::ground)
endif()
# Arbitrary bytes through the MCAP reader and every kept payload through the CDR codec (seeds:
# tests/data/mcap_seeds/README.md, one of them from @mcap/core's writer).
tofpilot_add_fuzzer(SRC fuzz/mcap_fuzzer.cpp LINKLIBS tofpilot::ground
                    SEEDS tests/data/mcap_seeds MAX_LEN 16384)
