// SPDX-License-Identifier: Apache-2.0
// Subcommands the avoidance component contributes to the `tofpilot` CLI (tofpilot::avoid_cli).
#pragma once

namespace CLI {
class App;
}

namespace tofpilot::avoid::cli {

/// Adds `decide` (the core over a recorded state_ToF.csv) to `app`; the chosen command stores
/// its exit status in `*exit_code`.
void add_decide_command(CLI::App& app, int* exit_code);
/// Adds `avoid` (the core behind DDS, one per drone).
void add_avoid_command(CLI::App& app, int* exit_code);

}  // namespace tofpilot::avoid::cli
