// SPDX-License-Identifier: Apache-2.0
// `tofpilot ground monitor` (a live view per drone) and `tofpilot ground takeoff|land|estop`.
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "tofpilot/dds/cli_options.hpp"
#include "tofpilot/ground/commands.hpp"
#include "tofpilot/ground/station.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/host/signals.hpp"

namespace tofpilot::ground::cli {
namespace {

using host::kExitRuntime;
using host::kExitUsage;

using Clock = std::chrono::steady_clock;

std::atomic<bool>& g_stop = host::stop_flag();  // SIGINT, SIGTERM

using CommonArgs = dds::DdsCliOptions;

void add_common(CLI::App* cmd, CommonArgs* a) { dds::add_dds_options(cmd, a); }

StationConfig station_config(const CommonArgs& a) {
  StationConfig c;
  c.dds = a.participant_config("tofpilot ground");
  return c;
}

using host::fixed;

double speed_of(const idl::DroneState& s) {
  return std::hypot(static_cast<double>(s.velocity_mps[0]), static_cast<double>(s.velocity_mps[1]));
}

nlohmann::ordered_json traffic_json(const TopicTraffic& t) {
  nlohmann::ordered_json j;
  j["rate_hz"] = std::round(t.rate_hz * 10.0) / 10.0;
  j["age_s"] = t.age_s < 0.0 ? nlohmann::ordered_json(nullptr)
                             : nlohmann::ordered_json(std::round(t.age_s * 1000.0) / 1000.0);
  j["count"] = t.count;
  return j;
}

nlohmann::ordered_json view_json(const StationView& v) {
  nlohmann::ordered_json j;
  j["uptime_s"] = std::round(v.uptime_s * 100.0) / 100.0;
  if (v.clock) {
    j["clock"] = {{"sim_time_s", static_cast<double>(v.clock->sim_time_ns) * 1e-9},
                  {"pacing", std::string(idl::to_string(v.clock->pacing))},
                  {"rate", v.clock->rate},
                  {"drone_count", v.clock->drone_count},
                  {"age_s", std::round(v.clock_age_s * 1000.0) / 1000.0}};
  } else {
    j["clock"] = nullptr;
  }
  j["drones"] = nlohmann::ordered_json::array();
  for (const DroneView& d : v.drones) {
    nlohmann::ordered_json o;
    o["drone_id"] = d.drone_id;
    if (d.state) {
      o["mode"] = std::string(idl::to_string(d.state->flight_mode));
      o["position_m"] = d.state->position_m;
      o["position_frame"] = std::string(idl::to_string(d.state->position_frame));
      o["speed_mps"] = speed_of(*d.state);
      o["yaw_deg"] = d.state->yaw_deg;
      o["battery_v"] = d.state->battery_v;
      o["battery"] = std::string(idl::to_string(d.state->battery_state));
    } else {
      o["mode"] = nullptr;
    }
    if (d.truth) o["truth_position_m"] = d.truth->position_m;
    o["decision"] = d.decision
                        ? nlohmann::ordered_json(std::string(idl::to_string(d.decision->branch)))
                        : nlohmann::ordered_json(nullptr);
    if (d.command) {
      o["last_command"] = {{"mode", std::string(idl::to_string(d.command->mode))},
                           {"source_id", d.command->source_id}};
    }
    o["topics"] = {{"state", traffic_json(d.state_traffic)},
                   {"depth", traffic_json(d.depth)},
                   {"command", traffic_json(d.command_traffic)},
                   {"decision", traffic_json(d.decision_traffic)}};
    o["state_publishers"] = d.state_publishers;
    o["link"] = std::string(to_string(d.health));
    if (d.link) {
      o["link_status"] = {{"kind", std::string(idl::to_string(d.link->link_kind))},
                          {"quality_pct", d.link->quality_pct},
                          {"loss_pct", d.link->loss_pct},
                          {"latency_ms", d.link->latency_ms}};
    }
    o["avoid_senders"] = d.avoid_senders;
    o["alerts"] = d.alerts;
    j["drones"].push_back(std::move(o));
  }
  j["alerts"] = v.alerts;
  return j;
}

std::string age_text(double age_s) {
  if (age_s < 0.0) return "-";
  if (age_s < 10.0) return fixed(age_s, 2);
  return fixed(age_s, 0);
}

std::string view_table(const StationView& v) {
  std::ostringstream out;
  out << "tofpilot ground  up " << fixed(v.uptime_s, 0) << " s   ";
  if (v.clock) {
    out << "sim " << fixed(static_cast<double>(v.clock->sim_time_ns) * 1e-9, 1) << " s ("
        << idl::to_string(v.clock->pacing);
    if (v.clock->pacing == idl::ClockPacing::kPaced) out << " " << fixed(v.clock->rate, 1) << "x";
    out << ")";
  } else {
    out << "no simulator clock";
  }
  out << "   " << v.drones.size() << " drone(s)\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-5s %-10s %7s %7s %5s %6s %6s %-13s %5s %5s %5s %6s %-6s\n",
                "drone", "mode", "x m", "y m", "z m", "m/s", "batt V", "decision", "depth", "state",
                "cmd", "age s", "link");
  out << line;
  for (const DroneView& d : v.drones) {
    const auto& s = d.state;
    std::snprintf(
        line, sizeof line, "%-5u %-10s %7s %7s %5s %6s %6s %-13s %5s %5s %5s %6s %-6s\n",
        static_cast<unsigned>(d.drone_id),
        s ? std::string(idl::to_string(s->flight_mode)).c_str() : "?",
        s ? fixed(s->position_m[0], 2).c_str() : "-", s ? fixed(s->position_m[1], 2).c_str() : "-",
        s ? fixed(s->position_m[2], 2).c_str() : "-", s ? fixed(speed_of(*s), 2).c_str() : "-",
        s ? fixed(s->battery_v, 2).c_str() : "-",
        d.decision ? std::string(idl::to_string(d.decision->branch)).c_str() : "-",
        fixed(d.depth.rate_hz, 0).c_str(), fixed(d.state_traffic.rate_hz, 0).c_str(),
        fixed(d.command_traffic.rate_hz, 0).c_str(), age_text(d.state_traffic.age_s).c_str(),
        std::string(to_string(d.health)).c_str());
    out << line;
  }
  for (const std::string& a : v.alerts) out << "! " << a << "\n";
  for (const DroneView& d : v.drones) {
    for (const std::string& a : d.alerts) out << "! drone " << d.drone_id << ": " << a << "\n";
  }
  return out.str();
}

struct MonitorArgs {
  CommonArgs common;
  double duration_s = 0.0;
  double interval_s = 0.5;
  bool json = false;
  std::vector<int> drones;
};

int run_monitor(const MonitorArgs& a) {
  host::catch_stop_signals();
  StationConfig config = station_config(a.common);
  for (const int id : a.drones) config.drones.insert(static_cast<std::uint16_t>(id));
  try {
    GroundStation station(config);
    const bool redraw = !a.json && isatty(STDOUT_FILENO) != 0;
    const auto start = Clock::now();
    auto next = start;
    for (;;) {
      next +=
          std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(a.interval_s));
      while (!g_stop && Clock::now() < next) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      const bool last =
          g_stop || (a.duration_s > 0.0 &&
                     std::chrono::duration<double>(Clock::now() - start).count() >= a.duration_s);
      const StationView v = station.view();
      if (a.json) {
        std::cout << view_json(v).dump() << "\n" << std::flush;
      } else {
        if (redraw) std::cout << "\033[H\033[2J";
        std::cout << view_table(v) << (redraw ? "" : "\n") << std::flush;
      }
      if (last) break;
    }
  } catch (const dds::DdsError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  return 0;
}

struct CommandArgs {
  CommonArgs common;
  int drone = -1;
  bool all = false;
  float height_m = 0.5f;
  double wait_s = 3.0;
  bool json = false;
};

/// Prints one line (or JSON object) per drone and the summary; 0 if every one is confirmed.
int report_outcomes(const CommandArgs& a, const std::string& verb,
                    const std::vector<CommandOutcome>& outcomes) {
  int failed = 0;
  double worst_ms = 0.0;
  for (const CommandOutcome& o : outcomes) {
    failed += o.confirmed() ? 0 : 1;
    worst_ms = std::max(worst_ms, o.latency_ms);
    if (a.json) {
      std::cout << nlohmann::ordered_json{{"drone_id", o.drone_id},
                                          {"command", verb},
                                          {"confirmed", o.confirmed()},
                                          {"latency_ms", o.latency_ms},
                                          {"detail", o.detail},
                                          {"result", to_string(o.result)},
                                          {"flight_mode", o.flight_mode
                                                              ? nlohmann::ordered_json(
                                                                    idl::to_string(*o.flight_mode))
                                                              : nlohmann::ordered_json(nullptr)}}
                       .dump()
                << "\n";
    } else {
      std::cout << "drone " << o.drone_id << ": " << verb << " "
                << (o.confirmed() ? "confirmed" : "NOT confirmed") << ", " << o.detail;
      if (o.confirmed() && o.latency_ms > 0.0)
        std::cout << " after " << fixed(o.latency_ms, 1) << " ms";
      std::cout << "\n";
    }
  }
  if (!a.json) {
    std::cout << verb << ": " << (outcomes.size() - static_cast<std::size_t>(failed)) << " of "
              << outcomes.size() << " drone(s) confirmed, slowest " << fixed(worst_ms, 1)
              << " ms\n";
  }
  return failed == 0 ? 0 : kExitRuntime;
}

std::string verb_of(idl::CommandMode mode) {
  switch (mode) {
    case idl::CommandMode::kTakeOff: return "takeoff";
    case idl::CommandMode::kLand: return "land";
    case idl::CommandMode::kEmergencyStop: return "estop";
    case idl::CommandMode::kResetEmergencyStop: return "reset";
    case idl::CommandMode::kIdle:
    case idl::CommandMode::kVelocity: break;
  }
  return std::string(idl::to_string(mode));
}

int run_command(const CommandArgs& a, idl::CommandMode mode) {
  const std::string verb = verb_of(mode);
  // The stop is sent whatever the ground can see: to a drone not heard, with no reader matched
  // yet (and then reported unconfirmed).
  const bool always = mode == idl::CommandMode::kEmergencyStop;
  if (a.drone < 0 && !a.all) {
    std::cerr << "error: ground " << verb << ": say which drones: --drone N or --all\n";
    return kExitUsage;
  }
  try {
    GroundStation station(station_config(a.common));
    const auto wait = std::chrono::milliseconds(static_cast<long>(a.wait_s * 1000.0));
    std::set<std::uint16_t> wanted;
    if (!a.all) wanted.insert(static_cast<std::uint16_t>(a.drone));
    // A stop for a named drone goes out at once (and again every 100 ms while unconfirmed),
    // without waiting to hear the drone or to match its reader first.
    if (always && !a.all) {
      return report_outcomes(
          a, verb, station.command({static_cast<std::uint16_t>(a.drone)}, mode, a.height_m, wait));
    }
    // States are transient-local: every live drone's latest state arrives right after discovery.
    if (!station.wait_for_drones(wanted, wait)) {
      std::cerr << "error: ground " << verb << ": "
                << (a.all ? std::string("no drone heard")
                          : "drone " + std::to_string(a.drone) + " not heard")
                << " within " << fixed(a.wait_s, 1) << " s on " << a.common.describe() << "\n";
      return kExitRuntime;
    }
    if (a.all) {
      // Others may still be arriving: give discovery a moment more for the rest.
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    if (!station.wait_for_command_reader(wait) && !always) {
      std::cerr << "error: ground " << verb << ": nobody reads tofpilot/command (no simulator "
                << "or bridge)\n";
      return kExitRuntime;
    }
    const std::vector<std::uint16_t> targets =
        a.all ? station.drones() : std::vector<std::uint16_t>{static_cast<std::uint16_t>(a.drone)};
    return report_outcomes(a, verb, station.command(targets, mode, a.height_m, wait));
  } catch (const dds::DdsError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
}

}  // namespace

void add_ground_command(CLI::App& app, int* exit_code) {
  CLI::App* ground = app.add_subcommand(
      "ground",
      "The ground station: watch every drone on the topics, and command take-off, land and "
      "emergency stop. All traffic stays on 127.0.0.1 unless --network lan is given.");
  ground->require_subcommand(1, 1);

  auto margs = std::make_shared<MonitorArgs>();
  CLI::App* monitor = ground->add_subcommand(
      "monitor",
      "A live view per drone: flight mode, position, speed, battery, last avoidance decision, "
      "topic rates (Hz), age of the last state, link health (ok / stale after 0.5 s / lost after "
      "2 s), and alerts (link lost, simulator gone, two avoidance participants for one drone, "
      "battery low). Redraws in place on a terminal; Ctrl-C stops it.");
  add_common(monitor, &margs->common);
  monitor->add_option("--drones", margs->drones, "Only these drone ids (default: all)")
      ->delimiter(',')
      ->check(CLI::Range(0, 65535));
  monitor->add_option("--duration", margs->duration_s, "Stop after this many s (0 = Ctrl-C)")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  monitor->add_option("--interval", margs->interval_s, "Refresh period in s")
      ->check(CLI::Range(0.05, 60.0))
      ->capture_default_str();
  monitor->add_flag("--json", margs->json, "One JSON object per refresh on stdout");
  monitor->callback([margs, exit_code] { *exit_code = run_monitor(*margs); });

  const auto add_verb = [&](const char* name, idl::CommandMode mode, const char* what) {
    auto cargs = std::make_shared<CommandArgs>();
    CLI::App* cmd = ground->add_subcommand(name, what);
    add_common(cmd, &cargs->common);
    CLI::Option* drone =
        cmd->add_option("--drone", cargs->drone, "The drone id")->check(CLI::Range(0, 65535));
    cmd->add_flag("--all", cargs->all, "Every drone heard on tofpilot/state")->excludes(drone);
    if (mode == idl::CommandMode::kTakeOff) {
      cmd->add_option("--height", cargs->height_m, "Take-off height in m")
          ->check(CLI::Range(0.2f, 1.2f))
          ->capture_default_str();
    }
    cmd->add_option("--wait", cargs->wait_s,
                    "Seconds to wait for the drones and for the states confirming the command")
        ->check(CLI::Range(0.1, 60.0))
        ->capture_default_str();
    cmd->add_flag("--json", cargs->json, "One JSON object per drone on stdout");
    cmd->callback([cargs, mode, exit_code] { *exit_code = run_command(*cargs, mode); });
  };
  add_verb("takeoff", idl::CommandMode::kTakeOff,
           "Take off (source 0, the ground); confirmed when the drone's state says taking off "
           "or flying; refused (exit 1) while its emergency stop is latched. The avoidance "
           "participant starts a fresh flight for it.");
  add_verb("land", idl::CommandMode::kLand,
           "Land; confirmed when the state says landing. The avoidance participant stops "
           "commanding that drone until the next take-off.");
  add_verb("estop", idl::CommandMode::kEmergencyStop,
           "Emergency stop: motors off at once, the drone falls, and it stays stopped (latched) "
           "until `tofpilot ground reset`. Always sent, to every target at the same time (also "
           "to one whose state says it is down), on tofpilot/estop, a path of its own that a "
           "command flood cannot delay; confirmed per drone when its state says stopped, "
           "from every publisher of that state, with the time it took.");
  add_verb("reset", idl::CommandMode::kResetEmergencyStop,
           "Clear a latched emergency stop, on purpose: only for a drone on the floor; "
           "confirmed when its state says landed again. It then needs a take-off to fly.");
}

}  // namespace tofpilot::ground::cli
