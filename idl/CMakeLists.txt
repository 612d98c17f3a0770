# SPDX-License-Identifier: Apache-2.0
# The DDS data model. The IDL in tofpilot/msg/ is the single source; code for both vendors is
# generated into the build tree at build time (never committed):
#   tofpilot::idl_fastdds  fastddsgen -> build/generated/idl/fastdds/tofpilot/msg/*.{h,cxx}
#   tofpilot::idl_cyclone  idlc       -> build/generated/idl/cyclone/tofpilot/msg/*.{h,c}
# Both libraries expose "tofpilot/msg/<name>.h"; never put both on one include path.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
find_program(TOFPILOT_FASTDDSGEN fastddsgen REQUIRED)
find_program(TOFPILOT_IDLC idlc REQUIRED)

set(TOFPILOT_IDL_FILES
  depth_frame drone_state command avoidance_decision link_status sim_clock)

set(fast_dir ${CMAKE_BINARY_DIR}/generated/idl/fastdds/tofpilot/msg)
set(cyc_dir ${CMAKE_BINARY_DIR}/generated/idl/cyclone/tofpilot/msg)
set(fast_sources)
set(cyc_sources)
foreach(name IN LISTS TOFPILOT_IDL_FILES)
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/tofpilot/msg/${name}.idl)
  set(fast_out ${fast_dir}/${name}.h ${fast_dir}/${name}.cxx
               ${fast_dir}/${name}PubSubTypes.h ${fast_dir}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${fast_out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${fast_dir}
    COMMAND ${TOFPILOT_FASTDDSGEN} -replace -d ${fast_dir} ${idl} > /dev/null
    DEPENDS ${idl}
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND fast_sources ${fast_dir}/${name}.cxx ${fast_dir}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${cyc_dir}/${name}.h ${cyc_dir}/${name}.c
    COMMAND ${CMAKE_COMMAND} -E make_directory ${cyc_dir}
    COMMAND ${TOFPILOT_IDLC} -x final -o ${cyc_dir} ${idl}
    DEPENDS ${idl}
    COMMENT "idlc ${name}.idl"
    VERBATIM)
  list(APPEND cyc_sources ${cyc_dir}/${name}.c)
endforeach()

add_library(tofpilot_idl_fastdds STATIC ${fast_sources})
add_library(tofpilot::idl_fastdds ALIAS tofpilot_idl_fastdds)
target_include_directories(tofpilot_idl_fastdds PUBLIC ${CMAKE_BINARY_DIR}/generated/idl/fastdds)
target_link_libraries(tofpilot_idl_fastdds PUBLIC fastrtps fastcdr)
set_target_properties(tofpilot_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(tofpilot_idl_cyclone STATIC ${cyc_sources})
add_library(tofpilot::idl_cyclone ALIAS tofpilot_idl_cyclone)
target_include_directories(tofpilot_idl_cyclone PUBLIC ${CMAKE_BINARY_DIR}/generated/idl/cyclone)
target_link_libraries(tofpilot_idl_cyclone PUBLIC CycloneDDS::ddsc)
set_target_properties(tofpilot_idl_cyclone PROPERTIES POSITION_INDEPENDENT_CODE ON)

# tofpilot::idl — vendor-neutral message structs and the topic table (no DDS headers).
add_library(tofpilot_idl STATIC src/names.cpp)
add_library(tofpilot::idl ALIAS tofpilot_idl)
target_include_directories(tofpilot_idl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tofpilot_idl PUBLIC cxx_std_20)
tofpilot_warnings(tofpilot_idl)

# tofpilot::dds — the vendor-neutral DDS layer. Each backend is its own object library so
# that the two generators' same-named headers never share an include path.
add_library(tofpilot_dds_fastdds OBJECT dds/src/fastdds_backend.cpp)
target_include_directories(tofpilot_dds_fastdds PRIVATE dds/include)
target_link_libraries(tofpilot_dds_fastdds PRIVATE tofpilot::idl tofpilot::idl_fastdds)
add_library(tofpilot_dds_cyclone OBJECT dds/src/cyclone_backend.cpp)
target_include_directories(tofpilot_dds_cyclone PRIVATE dds/include)
target_link_libraries(tofpilot_dds_cyclone PRIVATE tofpilot::idl tofpilot::idl_cyclone)
foreach(t tofpilot_dds_fastdds tofpilot_dds_cyclone)
  tofpilot_warnings(${t})
  # Vendor headers are not ours to keep warning-free.
  target_compile_options(${t} PRIVATE -Wno-conversion -Wno-sign-conversion -Wno-old-style-cast
                         -Wno-shadow -Wno-pedantic)
endforeach()

add_library(tofpilot_dds STATIC dds/src/participant.cpp
            $<TARGET_OBJECTS:tofpilot_dds_fastdds> $<TARGET_OBJECTS:tofpilot_dds_cyclone>)
add_library(tofpilot::dds ALIAS tofpilot_dds)
target_include_directories(tofpilot_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dds/include)
target_link_libraries(tofpilot_dds PUBLIC tofpilot::idl
                      PRIVATE tofpilot_idl_fastdds tofpilot_idl_cyclone)
tofpilot_warnings(tofpilot_dds)
