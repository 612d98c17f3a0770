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
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "tofpilot/host/child_process.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/host/signals.hpp"
#include "tofpilot/security/keystore.hpp"
#include "tofpilot/sim/commands.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct DemoArgs {
  std::string world = "maze";
  int drones = 3;
  double duration = std::numeric_limits<double>::quiet_NaN();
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
  bool json = false;    // the summary as JSON lines on stdout, everything else on stderr
  bool secure = false;  // a throw-away keystore in <out>/keystore, every participant secured
};

std::string num(double v) { return host::shortest(v); }

/// One participant: `tofpilot <args>`, by the name its log file has.
struct Child {
  std::string name;
  host::ChildProcess process;
};

/// The three command lines and where their output goes.
struct DemoPlan {
  std::string world_name;
  std::string out;   // the --out directory
  std::string plot;  // the floor plan sim serve writes
  double rate = 0.0;
  bool lockstep = true;
  double flight_s = 0.0;
  std::string positioning;  ///< "flow" or "absolute", as flown
  std::string keystore;     ///< --secure: where the throw-away keystore goes
  std::vector<std::string> avoid_args, sim_args, monitor_args;
};

/// How the drones know where they are: a swarm needs one shared frame, or nothing but the
/// sensor keeps its drones apart (each flow-deck estimate drifts in a frame of its own). For
/// more than one drone the world's flow deck becomes absolute positioning; an explicit
/// `--positioning flow` with a swarm is refused (check_demo_args).
std::string positioning_of(const DemoArgs& a, const World& world) {
  if (a.positioning != "world") return a.positioning;
  if (world.run.absolute_positioning || a.drones > 1) return "absolute";
  return "flow";
}

DemoPlan plan_demo(const DemoArgs& a, const World& world) {
  DemoPlan p;
  p.world_name = world.name;
  p.out = a.out;
  p.positioning = positioning_of(a, world);
  p.plot = p.out + "/" + std::filesystem::path(a.world).stem().string() + ".svg";
  p.rate = a.realtime ? 1.0 : a.rate;
  p.lockstep = p.rate <= 0.0;
  p.flight_s = std::isnan(a.duration) ? world.run.duration_s : a.duration;
  const std::vector<std::string> dds = {"--domain", std::to_string(a.domain)};
  p.avoid_args = {"avoid",
                  "--dds",
                  a.avoid_dds.empty() ? a.dds : a.avoid_dds,
                  "--vmax",
                  num(world.run.vmax_mps),
                  "--cruise-height",
                  num(world.run.cruise_height_m),
                  "--steering",
                  world.run.steering ? "on" : "off",
                  "--flight-time",
                  num(p.flight_s)};
  if (p.lockstep) p.avoid_args.emplace_back("--lockstep");
  p.avoid_args.insert(p.avoid_args.end(), {"--swarm-guard", a.swarm_guard});
  p.avoid_args.insert(p.avoid_args.end(), dds.begin(), dds.end());
  p.sim_args = {"sim",           "serve",
                "--world",       a.world,
                "--drones",      std::to_string(a.drones),
                "--seed",        std::to_string(a.seed),
                "--duration",    num(p.flight_s),
                "--dds",         a.dds,
                "--plot",        p.plot,
                "--positioning", positioning_of(a, world)};
  // A demo is one flight: a paced serve would otherwise go on serving after the landing.
  if (!p.lockstep)
    p.sim_args.insert(p.sim_args.end(), {"--rate", num(p.rate), "--end-when-landed"});
  p.sim_args.insert(p.sim_args.end(), dds.begin(), dds.end());
  if (a.json) p.sim_args.emplace_back("--json");
  const bool tty = isatty(STDOUT_FILENO) != 0;
  p.monitor_args = {"ground", "monitor", "--dds", a.dds, "--interval", tty ? "0.5" : "10"};
  p.monitor_args.insert(p.monitor_args.end(), dds.begin(), dds.end());
  if (a.secure) {
    p.keystore = p.out + "/keystore";
    const auto secured = [&p](std::vector<std::string>* args, const char* identity) {
      args->insert(args->end(), {"--security", p.keystore, "--identity", identity});
    };
    secured(&p.sim_args, "sim");
    secured(&p.avoid_args, "avoid");
    secured(&p.monitor_args, "ground");
  }
  return p;
}

/// --secure: a fresh keystore for this flight (the vendor's), one identity per participant.
bool make_demo_keystore(const DemoArgs& a, const DemoPlan& p) {
  try {
    std::filesystem::remove_all(p.keystore);
    security::create_keystore(p.keystore, a.dds,
                              {{"sim", security::Role::kDrone, {}},
                               {"avoid", security::Role::kAvoid, {}},
                               {"ground", security::Role::kGround, {}}},
                              2);
  } catch (const std::exception& e) {
    std::cerr << "error: --secure: " << e.what() << "\n";
    return false;
  }
  return true;
}

/// The world, the drone count and the output directory, or the usage error said.
bool check_demo_args(const DemoArgs& a, World* world) {
  try {
    *world = load_world(a.world);
  } catch (const WorldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
  if (a.drones > 1 && a.positioning == "flow") {
    std::cerr << "error: --positioning flow with " << a.drones
              << " drones: on the flow deck every drone's position drifts in a frame of its own, "
                 "so nothing keeps the swarm apart; use --positioning absolute (a shared frame, "
                 "as Lighthouse, UWB or motion capture give), or --drones 1\n";
    return false;
  }
  if (a.secure && !a.avoid_dds.empty() && a.avoid_dds != a.dds) {
    std::cerr << "error: --secure with --avoid-dds " << a.avoid_dds << " and --dds " << a.dds
              << ": with DDS Security on, Fast DDS 2.9 and Cyclone DDS 0.10 do not reliably "
                 "authenticate each other (docs/security.md#vendors); fly every participant on "
                 "one vendor\n";
    return false;
  }
  if (a.drones > static_cast<int>(world->spawns.size())) {
    std::cerr << "error: --drones " << a.drones << ": world " << world->name << " has "
              << world->spawns.size() << " spawn point(s)\n";
    return false;
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) {
    std::cerr << "error: --out " << a.out << ": " << ec.message() << "\n";
    return false;
  }
  return true;
}

void print_banner(const DemoArgs& a, const DemoPlan& p) {
  (a.json ? std::cerr : std::cout)
      << "tofpilot demo: world " << p.world_name << ", " << a.drones << " drone(s), "
      << (p.lockstep ? std::string("lockstep (as fast as the participants answer)")
                     : num(p.rate) + "x real time")
      << ", flight time " << num(p.flight_s) << " s; DDS " << a.dds
      << (a.avoid_dds.empty() || a.avoid_dds == a.dds ? "" : " (avoid on " + a.avoid_dds + ")")
      << ", domain " << a.domain << ", loopback only"
      << (a.secure ? "; DDS Security on (keystore " + p.keystore + ")" : "") << "\n"
      << "  positioning: " << p.positioning
      << (p.positioning == "absolute" && a.positioning == "world" && a.drones > 1
              ? " (a swarm needs a shared frame; the world flies the flow deck alone)"
              : "")
      << "\n"
      << "  processes: tofpilot sim serve | tofpilot avoid | tofpilot ground monitor; logs in "
      << p.out << "/\n"
      << std::flush;
}

/// avoid, the monitor (unless --no-monitor), then the simulator last (it starts the flight).
/// @throws tofpilot::Error when a process cannot be created.
std::vector<Child> start_participants(const DemoArgs& a, const DemoPlan& p) {
  const std::string& out = p.out;
  std::error_code ec;
  for (const char* f : {"/avoid.log", "/ground.log", "/sim.log", "/summary.txt"}) {
    std::filesystem::remove(out + f, ec);  // fresh logs (children append)
  }
  std::vector<Child> children;
  try {
    children.push_back({"avoid", host::ChildProcess::self(
                                     p.avoid_args, {out + "/avoid.log", out + "/avoid.log"})});
    if (!a.no_monitor) {
      children.push_back(
          {"ground", host::ChildProcess::self(p.monitor_args,
                                              {a.json ? "/dev/stderr" : "", out + "/ground.log"})});
    }
    children.push_back(
        {"sim", host::ChildProcess::self(p.sim_args, {out + "/summary.txt", out + "/sim.log"})});
  } catch (...) {
    for (auto& c : children) c.process.stop(std::chrono::milliseconds(3000));  // cleanly
    throw;
  }
  return children;
}

/// Until the simulator (the last child) finishes, another child dies, or Ctrl-C; true if one
/// ended before the flight did.
bool wait_for_flight(std::vector<Child>& children, const std::atomic<bool>& stop) {
  Child& sim = children.back();
  while (!stop) {
    if (!sim.process.running()) return false;
    for (auto& c : children) {
      if (&c != &sim && !c.process.running()) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

/// The simulator first (it prints the summary and the plot), then the others; false if one had
/// to be killed.
bool stop_participants(std::vector<Child>& children) {
  Child& sim = children.back();
  bool all_clean = sim.process.stop(std::chrono::milliseconds(10000));
  for (auto& c : children) {
    if (&c != &sim) all_clean = c.process.stop(std::chrono::milliseconds(5000)) && all_clean;
  }
  return all_clean;
}

int run_demo(const DemoArgs& a) {
  World world;
  if (!check_demo_args(a, &world)) return host::kExitUsage;
  const DemoPlan plan = plan_demo(a, world);
  if (a.secure && !make_demo_keystore(a, plan)) return host::kExitRuntime;
  print_banner(a, plan);
  const std::atomic<bool>& stop = host::catch_stop_signals();
  std::vector<Child> children;
  try {
    children = start_participants(a, plan);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return host::kExitRuntime;
  }
  const bool early_exit = wait_for_flight(children, stop);
  const int stop_signal = host::stop_signal();
  const bool all_clean = stop_participants(children);

  const std::string& out = plan.out;
  if (a.json) {
    std::cout << host::read_file(out + "/summary.txt") << std::flush;
  } else {
    std::cout << "\n" << host::read_file(out + "/summary.txt");
  }
  std::ostream& tail = a.json ? std::cerr : std::cout;
  bool ok = true;
  for (const auto& c : children) {
    const bool fine = c.process.exited_cleanly();
    ok = ok && fine;
    if (!fine) {
      tail << "! " << c.name << ": " << c.process.exit_text() << " (log: " << out << "/" << c.name
           << ".log)\n";
    }
  }
  if (!all_clean) tail << "! a participant did not stop within its grace time: killed\n";
  if (std::filesystem::exists(plan.plot)) tail << "plot: " << plan.plot << "\n";
  tail << "logs: " << out << "/sim.log, " << out << "/avoid.log"
       << (a.no_monitor ? "" : ", " + out + "/ground.log") << "\n";
  if (stop_signal != 0) {
    tail << "stopped by " << (stop_signal == SIGINT ? "Ctrl-C" : "SIGTERM")
         << "; every participant shut down\n";
    return host::exit_code_for_signal(stop_signal);
  }
  if (early_exit) tail << "! a participant ended before the flight did\n";
  return ok && !early_exit ? 0 : host::kExitRuntime;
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
  cmd->add_option("--world", a->world,
                  "World: a bundled name, room:<seed> (a generated room) or a YAML file")
      ->capture_default_str();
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
                  "flow (flow deck), absolute (Lighthouse-like) or world (the world's; absolute "
                  "for more than one drone: a swarm needs a shared frame, and flow is refused "
                  "with more than one drone)")
      ->check(CLI::IsMember({"flow", "absolute", "world"}))
      ->capture_default_str();
  cmd->add_option("--swarm-guard", a->swarm_guard,
                  "on: drones keep apart using each other's states; off: the paper policy alone")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_flag("--secure", a->secure,
                "Fly the whole loop with DDS Security: a throw-away keystore in <out>/keystore "
                "(made afresh each run, valid two days) and one identity per participant (sim: "
                "drone, avoid: avoid, ground monitor: ground); docs/security.md");
  cmd->add_flag("--json", a->json,
                "The simulator's summary as one JSON object per drone on stdout (keys: `sim run "
                "--json`); the banner and the rest go to stderr");
  cmd->callback([a, exit_code] { *exit_code = run_demo(*a); });
}

}  // namespace tofpilot::sim::cli
