// SPDX-License-Identifier: Apache-2.0
// `tofpilot demo`: the whole system as separate processes on the loopback default: the
// simulator (`sim serve`), the avoidance participant (`avoid`) and the ground station
// (`ground monitor`), knowing each other only through the DDS topics. Flies to the end, stops
// everything cleanly, prints the summary and writes the SVG plot. Ctrl-C stops every child.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "tofpilot/host/child_process.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/signals.hpp"
#include "tofpilot/sim/commands.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct DemoArgs {
  std::string world = "maze";
  int drones = 3;
  double duration = NAN;
  std::uint64_t seed = 7;
  double rate = 0.0;
  bool realtime = false;
  std::string dds = "fastdds";
  std::string avoid_dds;  // empty: the same as --dds
  std::uint32_t domain = 0;
  std::string out = "tofpilot-demo";
  bool no_monitor = false;
  std::string positioning = "world";
  std::string swarm_guard = "on";
};

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// One participant: `tofpilot <args>`, by the name its log file has.
struct Child {
  std::string name;
  host::ChildProcess process;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int run_demo(const DemoArgs& a) {
  World world;
  try {
    world = load_world(a.world);
  } catch (const WorldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  if (a.drones > static_cast<int>(world.spawns.size())) {
    std::cerr << "error: --drones " << a.drones << ": world " << world.name << " has "
              << world.spawns.size() << " spawn point(s)\n";
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) {
    std::cerr << "error: --out " << a.out << ": " << ec.message() << "\n";
    return 2;
  }
  const std::string out = a.out;
  const std::string name = std::filesystem::path(a.world).stem().string();
  const std::string plot = out + "/" + name + ".svg";
  const double rate = a.realtime ? 1.0 : a.rate;
  const bool lockstep = rate <= 0.0;
  const double flight_s = std::isnan(a.duration) ? world.run.duration_s : a.duration;
  const std::vector<std::string> dds = {"--domain", std::to_string(a.domain)};

  std::vector<std::string> avoid_args = {"avoid",
                                         "--dds",
                                         a.avoid_dds.empty() ? a.dds : a.avoid_dds,
                                         "--vmax",
                                         num(world.run.vmax_mps),
                                         "--cruise-height",
                                         num(world.run.cruise_height_m),
                                         "--steering",
                                         world.run.steering ? "on" : "off",
                                         "--flight-time",
                                         num(flight_s)};
  if (lockstep) avoid_args.emplace_back("--lockstep");
  avoid_args.emplace_back("--swarm-guard");
  avoid_args.push_back(a.swarm_guard);
  avoid_args.insert(avoid_args.end(), dds.begin(), dds.end());
  std::vector<std::string> sim_args = {"sim",        "serve",
                                       "--world",    a.world,
                                       "--drones",   std::to_string(a.drones),
                                       "--seed",     std::to_string(a.seed),
                                       "--duration", num(flight_s),
                                       "--dds",      a.dds,
                                       "--plot",     plot};
  sim_args.emplace_back("--positioning");
  sim_args.push_back(a.positioning);
  if (!lockstep) {
    sim_args.emplace_back("--rate");
    sim_args.push_back(num(rate));
  }
  sim_args.insert(sim_args.end(), dds.begin(), dds.end());
  const bool tty = isatty(STDOUT_FILENO) != 0;
  std::vector<std::string> monitor_args = {"ground", "monitor",    "--dds",
                                           a.dds,    "--interval", tty ? "0.5" : "10"};
  monitor_args.insert(monitor_args.end(), dds.begin(), dds.end());

  std::cout
      << "tofpilot demo: world " << world.name << ", " << a.drones << " drone(s), "
      << (lockstep ? std::string("lockstep (as fast as the participants answer)")
                   : num(rate) + "x real time")
      << ", flight time " << num(flight_s) << " s; DDS " << a.dds
      << (a.avoid_dds.empty() || a.avoid_dds == a.dds ? "" : " (avoid on " + a.avoid_dds + ")")
      << ", domain " << a.domain << ", loopback only\n"
      << "  processes: tofpilot sim serve | tofpilot avoid | tofpilot ground monitor; logs in "
      << out << "/\n"
      << std::flush;

  const std::atomic<bool>& stop = host::catch_stop_signals();

  for (const char* f : {"/avoid.log", "/ground.log", "/sim.log", "/summary.txt"}) {
    std::filesystem::remove(out + f, ec);  // fresh logs (children append)
  }
  std::vector<Child> children;
  try {
    children.push_back(
        {"avoid", host::ChildProcess::self(avoid_args, {out + "/avoid.log", out + "/avoid.log"})});
    if (!a.no_monitor) {
      children.push_back(
          {"ground", host::ChildProcess::self(monitor_args, {"", out + "/ground.log"})});
    }
    children.push_back(
        {"sim", host::ChildProcess::self(sim_args, {out + "/summary.txt", out + "/sim.log"})});
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    for (auto& c : children) c.process.stop(std::chrono::milliseconds(3000));
    return 1;
  }
  Child& sim = children.back();
  // Until the simulator finishes, a child dies, or Ctrl-C.
  bool early_exit = false;
  while (!stop) {
    if (!sim.process.running()) break;
    for (auto& c : children) {
      if (&c != &sim && !c.process.running()) early_exit = true;
    }
    if (early_exit) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const int stop_signal = host::stop_signal();
  // The simulator first (it prints the summary and the plot), then the others.
  bool all_clean = sim.process.stop(std::chrono::milliseconds(10000));
  for (auto& c : children) {
    if (&c != &sim) all_clean = c.process.stop(std::chrono::milliseconds(5000)) && all_clean;
  }
  std::cout << "\n" << slurp(out + "/summary.txt");
  bool ok = true;
  for (const auto& c : children) {
    const bool fine = c.process.exited_cleanly();
    ok = ok && fine;
    if (!fine) {
      std::cout << "! " << c.name << ": " << c.process.exit_text() << " (log: " << out << "/"
                << c.name << ".log)\n";
    }
  }
  if (!all_clean) std::cout << "! a participant did not stop within its grace time: killed\n";
  if (std::filesystem::exists(plot)) std::cout << "plot: " << plot << "\n";
  std::cout << "logs: " << out << "/sim.log, " << out << "/avoid.log"
            << (a.no_monitor ? "" : ", " + out + "/ground.log") << "\n";
  if (stop_signal != 0) {
    std::cout << "stopped by " << (stop_signal == SIGINT ? "Ctrl-C" : "SIGTERM")
              << "; every participant shut down\n";
    return host::exit_code_for_signal(stop_signal);
  }
  if (early_exit) std::cout << "! a participant ended before the flight did\n";
  return ok && !early_exit ? 0 : 1;
}

}  // namespace

void add_demo_command(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Fly a simulated flight with the whole system: starts `tofpilot sim serve`, `tofpilot "
      "avoid` and `tofpilot ground monitor` as separate processes that know each other only "
      "through the DDS topics (loopback only), flies to the end, stops them cleanly, prints the "
      "summary and writes the SVG plot (and the logs) to --out. Ctrl-C stops everything.\n"
      "Default lockstep: deterministic and as fast as the participants answer; --realtime or "
      "--rate X to watch it live in the ground monitor.");
  cmd->add_option("--world", a->world, "World name or YAML file")->capture_default_str();
  cmd->add_option("--drones", a->drones, "Number of drones (one per world spawn)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--duration", a->duration,
                  "Flight time in s (the avoidance core lands then; default: the world's)")
      ->check(CLI::Range(1.0, 86400.0));
  cmd->add_option("--seed", a->seed, "Simulation seed")->capture_default_str();
  CLI::Option* realtime = cmd->add_flag("--realtime", a->realtime, "Fly at real time");
  cmd->add_option("--rate", a->rate, "Fly at this many times real time")
      ->check(CLI::Range(0.01, 1000.0))
      ->excludes(realtime);
  cmd->add_option("--dds", a->dds, "DDS vendor of every participant")
      ->check(CLI::IsMember({"fastdds", "cyclone"}))
      ->capture_default_str();
  cmd->add_option("--avoid-dds", a->avoid_dds, "DDS vendor of the avoidance participant")
      ->check(CLI::IsMember({"fastdds", "cyclone"}));
  cmd->add_option("--domain", a->domain, "DDS domain id")->capture_default_str();
  cmd->add_option("--out", a->out, "Directory for the plot, the summary and the logs")
      ->capture_default_str();
  cmd->add_flag("--no-monitor", a->no_monitor, "Do not start the ground monitor");
  cmd->add_option("--positioning", a->positioning,
                  "flow (flow deck), absolute (Lighthouse-like) or world (the world's)")
      ->check(CLI::IsMember({"flow", "absolute", "world"}))
      ->capture_default_str();
  cmd->add_option("--swarm-guard", a->swarm_guard,
                  "on: drones keep apart using each other's states; off: the paper policy alone")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->callback([a, exit_code] { *exit_code = run_demo(*a); });
}

}  // namespace tofpilot::sim::cli
