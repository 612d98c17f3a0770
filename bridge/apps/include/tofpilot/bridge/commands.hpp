// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <CLI/CLI.hpp>

namespace tofpilot::bridge::cli {

/// `tofpilot bridge --config crazyflies.yaml`.
void add_bridge_command(CLI::App& app, int* exit_code);
/// `tofpilot bench bridge` (after the `bench` command exists).
void add_bridge_bench(CLI::App& app, int* exit_code);

}  // namespace tofpilot::bridge::cli
