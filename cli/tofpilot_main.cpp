// SPDX-License-Identifier: Apache-2.0
// The umbrella `tofpilot` command. It only wires subcommands; each component contributes its
// own from its apps/ directory (<component>/apps/include/tofpilot/<component>/commands.hpp).
#include <CLI/CLI.hpp>

#include "tofpilot/avoid/commands.hpp"
#include "tofpilot/bridge/commands.hpp"
#include "tofpilot/dds/commands.hpp"
#include "tofpilot/ground/commands.hpp"
#include "tofpilot/sim/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "tofpilot: depth-based obstacle avoidance for nano-drones with a multi-zone ToF sensor.\n"
      "Run 'tofpilot <command> --help' for the options of a command."};
  app.name("tofpilot");
  app.require_subcommand(1, 1);
  app.set_version_flag("--version", std::string(TOFPILOT_VERSION));
  int exit_code = 0;
  tofpilot::avoid::cli::add_decide_command(app, &exit_code);
  tofpilot::avoid::cli::add_avoid_command(app, &exit_code);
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
