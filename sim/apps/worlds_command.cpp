// SPDX-License-Identifier: Apache-2.0
// `tofpilot sim worlds`: the bundled worlds and the generated rooms.
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "sim_cli.hpp"

#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"

namespace tofpilot::sim::cli {
namespace {

using host::fixed;
using host::kExitRuntime;
using host::kExitUsage;

int run_worlds() {
  for (const auto& name : bundled_world_names()) {
    try {
      const World w = load_world(name);
      std::cout << name << ": " << w.description << " (" << w.obstacles.size() << " obstacles, "
                << w.people.size() << " people, " << w.spawns.size() << " spawns)\n";
    } catch (const WorldError& e) {
      std::cout << name << ": cannot load: " << e.what() << "\n";
      return kExitRuntime;
    }
  }
  // Generated rooms: one per seed, never tuned on (docs/world-format.md, "Generated rooms").
  const World example = load_world("room:1");
  std::cout << "room:<seed>: a generated room for any seed, e.g. room:1: " << example.description
            << " (" << example.obstacles.size() << " obstacles, 0 people, " << example.spawns.size()
            << " spawns)\n";
  return 0;
}

}  // namespace

void add_worlds_command(CLI::App* sim, int* exit_code) {
  CLI::App* worlds = sim->add_subcommand(
      "worlds", "List the bundled worlds, and the generated rooms room:<seed>.");
  worlds->callback([exit_code] { *exit_code = run_worlds(); });
}

}  // namespace tofpilot::sim::cli
