// SPDX-License-Identifier: Apache-2.0
// The `tofpilot` command tree, built in one place so that the executable and the tests that
// walk every subcommand's options see the same tree.
#pragma once

#include <CLI/CLI.hpp>

namespace tofpilot::cli {

/// Adds every component's subcommands to `app` and the checks every option shares (numbers are
/// plain and finite). The chosen command's exit status goes to `*exit_code`.
void build_app(CLI::App& app, int* exit_code);

/// Parses and runs: 0 on success, the command's status, or host::kExitUsage (2) for any usage
/// error (an unknown option, a value out of range, NaN), after CLI11 has printed why.
int run(CLI::App& app, int argc, char** argv, const int* exit_code);

}  // namespace tofpilot::cli
