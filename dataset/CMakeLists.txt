# SPDX-License-Identifier: Apache-2.0
# tofpilot::dataset — readers of the Matrix ToF flight dataset (../shared/datasets, read in
# place, never copied): the state_ToF.csv frames, the comma-separated state, Vicon and golden
# files, the golden files' decision format and a run of the core over a record.
add_library(tofpilot_dataset STATIC src/tof_csv.cpp src/csv_table.cpp src/decisions.cpp)
add_library(tofpilot::dataset ALIAS tofpilot_dataset)
target_include_directories(tofpilot_dataset PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tofpilot_dataset PUBLIC tofpilot::onboard tofpilot::host)
tofpilot_warnings(tofpilot_dataset)

if(TOFPILOT_BUILD_TESTING)
  tofpilot_add_test(SRC test/tof_csv_test.cpp LINKLIBS tofpilot::dataset)
  tofpilot_add_test(SRC test/csv_table_test.cpp LINKLIBS tofpilot::dataset)
endif()
# Arbitrary bytes as a state_ToF.csv, every accepted frame through the core (hand-made seeds,
# not dataset-derived).
tofpilot_add_fuzzer(SRC fuzz/tof_csv_fuzzer.cpp LINKLIBS tofpilot::dataset
                    SEEDS tests/data/tof_csv_seeds MAX_LEN 8192)
