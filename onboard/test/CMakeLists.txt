# SPDX-License-Identifier: Apache-2.0
tofpilot_add_test(SRC golden_test.cpp LINKLIBS tofpilot::dataset LABELS golden)
tofpilot_add_test(SRC features_test.cpp LINKLIBS tofpilot::onboard tofpilot_onboard_reference)
tofpilot_add_test(SRC paper_policy_test.cpp LINKLIBS tofpilot::onboard)
tofpilot_add_test(SRC setpoint_shaper_test.cpp LINKLIBS tofpilot::onboard)
tofpilot_add_test(SRC supervisor_test.cpp LINKLIBS tofpilot::onboard)
tofpilot_add_test(SRC core_no_alloc_test.cpp LINKLIBS tofpilot::dataset tofpilot::testing)
tofpilot_count_malloc(onboard_core_no_alloc_test)
