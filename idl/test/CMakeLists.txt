# SPDX-License-Identifier: Apache-2.0
tofpilot_add_gtest(SRC idl_fields_test.cpp LINKLIBS tofpilot::idl)
target_compile_definitions(idl_idl_fields_test PRIVATE TOFPILOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
tofpilot_add_gtest(SRC cdr_test.cpp LINKLIBS tofpilot::idl)
