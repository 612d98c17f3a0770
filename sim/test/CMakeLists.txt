# SPDX-License-Identifier: Apache-2.0
tofpilot_add_test(SRC plot_test.cpp LINKLIBS tofpilot::sim tofpilot::testing)
# The paper's experiments (minutes of simulated flight each): labelled so the sanitizer run,
# which covers the same code through the unit tests, can leave them out.
tofpilot_add_test(SRC paper_validation_test.cpp LINKLIBS tofpilot::sim LABELS validation)
tofpilot_add_test(SRC drone_model_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_test(SRC scene_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_test(SRC tof_emulator_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_test(SRC engine_test.cpp LINKLIBS tofpilot::sim)
tofpilot_add_test(SRC sim_cli_test.cpp LINKLIBS tofpilot::testing nlohmann_json::nlohmann_json
                  LABELS cli USES_CLI)
