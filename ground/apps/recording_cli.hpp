// SPDX-License-Identifier: Apache-2.0
// What the recording subcommands share (ground/apps only); one add_*_command per file.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tofpilot/ground/mcap.hpp"

namespace tofpilot::ground::cli {

/// The file (as far as it is intact: File::problems), or std::nullopt with "error: ..." said on
/// stderr when it cannot be read at all.
[[nodiscard]] std::optional<mcap::File> read_recording(const std::string& path);
/// One line per problem on stderr: `<file>: offset <n>: <what>`.
void print_problems(const std::string& file, const std::vector<mcap::Problem>& problems);

void add_record_command(CLI::App& app, int* exit_code);
void add_replay_command(CLI::App& app, int* exit_code);
void add_import_command(CLI::App& app, int* exit_code);
void add_inspect_command(CLI::App& app, int* exit_code);

}  // namespace tofpilot::ground::cli
