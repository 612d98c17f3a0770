// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <CLI/CLI.hpp>

namespace tofpilot::ground::cli {

/// `tofpilot ground monitor|takeoff|land|estop`.
void add_ground_command(CLI::App& app, int* exit_code);

/// `tofpilot record`, `tofpilot replay`, `tofpilot inspect`.
void add_recording_commands(CLI::App& app, int* exit_code);

/// `tofpilot plot`.
void add_plot_command(CLI::App& app, int* exit_code);

/// `tofpilot bench record` (after `bench` exists).
void add_record_bench(CLI::App& app, int* exit_code);

}  // namespace tofpilot::ground::cli
