# SPDX-License-Identifier: Apache-2.0
# tofpilot::dds — the vendor-neutral DDS layer: Participant, typed and raw writers and readers,
# QoS from the topic table, validation. Each backend is its own object library so that the two
# generators' same-named headers never share an include path; no vendor header is included
# outside src/.
add_library(tofpilot_dds_fastdds OBJECT src/fastdds_backend.cpp)
target_include_directories(tofpilot_dds_fastdds PRIVATE include)
target_link_libraries(tofpilot_dds_fastdds PRIVATE tofpilot::idl tofpilot::idl_fastdds)
add_library(tofpilot_dds_cyclone OBJECT src/cyclone_backend.cpp src/loopback_bind.cpp)
target_include_directories(tofpilot_dds_cyclone PRIVATE include)
target_link_libraries(tofpilot_dds_cyclone PRIVATE tofpilot::idl tofpilot::idl_cyclone)
foreach(t tofpilot_dds_fastdds tofpilot_dds_cyclone)
  tofpilot_warnings(${t})
endforeach()

add_library(tofpilot_dds STATIC src/participant.cpp src/estop_inbox.cpp
            $<TARGET_OBJECTS:tofpilot_dds_fastdds> $<TARGET_OBJECTS:tofpilot_dds_cyclone>)
add_library(tofpilot::dds ALIAS tofpilot_dds)
target_include_directories(tofpilot_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tofpilot_dds PUBLIC tofpilot::idl tofpilot::host
                      PRIVATE tofpilot::idl_fastdds tofpilot::idl_cyclone)
tofpilot_warnings(tofpilot_dds)

add_subdirectory(apps)
if(TOFPILOT_BUILD_TESTING)
  add_subdirectory(test)
endif()
