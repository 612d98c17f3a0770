# SPDX-License-Identifier: Apache-2.0
# The avoidance core on the host.
#   tofpilot::avoid              AvoidService: one core + supervisor per drone over the IDL
#                                messages (decisions, frame-timeout stop-and-hold, the ground's
#                                commands, the swarm guard); no DDS. The simulator's in-process
#                                controller and `replay --into-avoid` run it.
#   tofpilot::avoid_participant  AvoidParticipant: the service behind DDS
#   tofpilot::avoid_cli          `tofpilot avoid`, `tofpilot decide`
add_library(tofpilot_avoid STATIC src/avoid_service.cpp)
add_library(tofpilot::avoid ALIAS tofpilot_avoid)
target_include_directories(tofpilot_avoid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tofpilot_avoid PUBLIC tofpilot::onboard tofpilot::idl)
tofpilot_warnings(tofpilot_avoid)

add_library(tofpilot_avoid_participant STATIC src/avoid_participant.cpp)
add_library(tofpilot::avoid_participant ALIAS tofpilot_avoid_participant)
target_link_libraries(tofpilot_avoid_participant PUBLIC tofpilot::avoid tofpilot::dds)
tofpilot_warnings(tofpilot_avoid_participant)

add_library(tofpilot_avoid_cli STATIC apps/avoid_command.cpp apps/decide_command.cpp)
add_library(tofpilot::avoid_cli ALIAS tofpilot_avoid_cli)
target_include_directories(tofpilot_avoid_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps/include)
target_link_libraries(tofpilot_avoid_cli PRIVATE tofpilot::avoid_participant tofpilot::dataset
                      tofpilot::dds_options tofpilot::host CLI11::CLI11)
tofpilot_warnings(tofpilot_avoid_cli)

if(TOFPILOT_BUILD_TESTING)
  tofpilot_add_test(SRC test/avoid_service_test.cpp LINKLIBS tofpilot::avoid)
  tofpilot_add_test(SRC test/avoid_cli_test.cpp LINKLIBS tofpilot::testing LABELS cli USES_CLI)
  tofpilot_add_test(SRC test/decide_cli_test.cpp LINKLIBS tofpilot::testing LABELS cli USES_CLI)
endif()
