// SPDX-License-Identifier: Apache-2.0
// Subcommands the DDS layer contributes to the `tofpilot` CLI: `topic list|echo|hz|pub`.
#pragma once

namespace CLI {
class App;
}

namespace tofpilot::dds::cli {

void add_commands(CLI::App& app, int* exit_code);

/// `bench dds` (and its internal `bench dds-pong`).
void add_bench_commands(CLI::App& app, int* exit_code);

}  // namespace tofpilot::dds::cli
