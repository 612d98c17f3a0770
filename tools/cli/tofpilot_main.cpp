// SPDX-License-Identifier: Apache-2.0
// The umbrella `tofpilot` command. It only wires subcommands; each component contributes its
// own from its apps/ directory.
#include <CLI/CLI.hpp>

#include "../../bridge/apps/commands.hpp"
#include "../../ground/apps/commands.hpp"
#include "../../idl/dds/apps/commands.hpp"
#include "../../onboard/apps/commands.hpp"
#include "../../sim/apps/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "tofpilot: depth-based obstacle avoidance for nano-drones with a multi-zone ToF sensor.\n"
      "Run 'tofpilot <command> --help' for the options of a command."};
  app.name("tofpilot");
  app.require_subcommand(1, 1);
  app.set_version_flag("--version", std::string(TOFPILOT_VERSION));
  int exit_code = 0;
  tofpilot::onboard::cli::add_commands(app, &exit_code);
  tofpilot::onboard::cli::add_avoid_command(app, &exit_code);
  tofpilot::dds::cli::add_commands(app, &exit_code);
  tofpilot::dds::cli::add_bench_commands(app, &exit_code);
  tofpilot::sim::cli::add_commands(app, &exit_code);
  tofpilot::ground::cli::add_ground_command(app, &exit_code);
  tofpilot::ground::cli::add_recording_commands(app, &exit_code);
  tofpilot::ground::cli::add_plot_command(app, &exit_code);
  tofpilot::bridge::cli::add_bridge_command(app, &exit_code);
  tofpilot::sim::cli::add_demo_command(app, &exit_code);
  tofpilot::sim::cli::add_loop_bench(app, &exit_code);
  tofpilot::bridge::cli::add_bridge_bench(app, &exit_code);
  tofpilot::ground::cli::add_record_bench(app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return exit_code;
}
