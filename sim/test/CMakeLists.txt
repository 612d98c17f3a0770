# SPDX-License-Identifier: Apache-2.0
tofpilot_add_gtest(SRC geometry_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_gtest(SRC plot_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_gtest(SRC world_loader_test.cpp LINKLIBS tofpilot::sim)
