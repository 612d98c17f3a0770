# SPDX-License-Identifier: Apache-2.0
tofpilot_add_gtest(SRC geometry_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_gtest(SRC plot_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_gtest(SRC world_loader_test.cpp LINKLIBS tofpilot::sim)
# The paper's experiments (minutes of simulated flight each): labelled so the sanitizer run,
# which covers the same code through the unit tests, can leave them out.
tofpilot_add_gtest(SRC paper_validation_test.cpp LINKLIBS tofpilot::sim LABELS validation)
tofpilot_add_gtest(SRC drone_model_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_gtest(SRC scene_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_gtest(SRC tof_emulator_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_gtest(SRC engine_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_gtest(SRC sim_cli_test.cpp LINKLIBS tofpilot::testing_cli nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(sim_sim_cli_test tofpilot)  # target = <component>_<file stem>
