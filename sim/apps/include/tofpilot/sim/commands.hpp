// SPDX-License-Identifier: Apache-2.0
// Subcommands the simulator contributes to the `tofpilot` CLI.
#pragma once

namespace CLI {
class App;
}

namespace tofpilot::sim::cli {

/// Adds `sim` (run, sweep, bench, worlds) to `app`; the chosen command stores its exit status
/// in `*exit_code`.
void add_commands(CLI::App& app, int* exit_code);
/// Adds `demo`: sim serve, avoid and ground monitor as separate processes.
void add_demo_command(CLI::App& app, int* exit_code);
/// Adds `bench loop` (needs `bench`, from the DDS commands, to exist).
void add_loop_bench(CLI::App& app, int* exit_code);

}  // namespace tofpilot::sim::cli
