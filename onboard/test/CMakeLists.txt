# SPDX-License-Identifier: Apache-2.0
tofpilot_add_gtest(SRC golden_test.cpp LINKLIBS tofpilot::onboard_cli LABELS golden)
tofpilot_add_gtest(SRC features_test.cpp LINKLIBS tofpilot::onboard tofpilot::testing)
tofpilot_add_gtest(SRC paper_policy_test.cpp LINKLIBS tofpilot::onboard)
tofpilot_add_gtest(SRC setpoint_shaper_test.cpp LINKLIBS tofpilot::onboard)
tofpilot_add_gtest(SRC supervisor_test.cpp LINKLIBS tofpilot::onboard)
