# SPDX-License-Identifier: Apache-2.0
tofpilot_add_gtest(SRC golden_test.cpp LINKLIBS tofpilot::onboard_cli LABELS golden)
