// SPDX-License-Identifier: Apache-2.0
// Subcommands the onboard component contributes to the `tofpilot` CLI.
#pragma once

namespace CLI {
class App;
}

namespace tofpilot::onboard::cli {

/// Adds `decide` to `app`; the chosen command stores its exit status in `*exit_code`.
void add_commands(CLI::App& app, int* exit_code);
/// Adds `avoid` (the core behind DDS; tofpilot::avoid_cli).
void add_avoid_command(CLI::App& app, int* exit_code);

}  // namespace tofpilot::onboard::cli
