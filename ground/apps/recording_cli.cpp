// SPDX-License-Identifier: Apache-2.0
// `tofpilot record`, `replay`, `import-dataset`, `inspect` (docs/recording.md): the command
// group's registration and what its subcommands share.
#include "recording_cli.hpp"

#include <iostream>

#include "tofpilot/ground/commands.hpp"

namespace tofpilot::ground::cli {

void print_problems(const std::string& file, const std::vector<mcap::Problem>& problems) {
  for (const mcap::Problem& p : problems) {
    std::cerr << file << ": offset " << p.offset << ": " << p.what << "\n";
  }
}

std::optional<mcap::File> read_recording(const std::string& path) {
  try {
    return mcap::File::read(path);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return std::nullopt;
  }
}

void add_recording_commands(CLI::App& app, int* exit_code) {
  add_record_command(app, exit_code);
  add_replay_command(app, exit_code);
  add_import_command(app, exit_code);
  add_inspect_command(app, exit_code);
}

}  // namespace tofpilot::ground::cli
