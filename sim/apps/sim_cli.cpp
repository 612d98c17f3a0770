// SPDX-License-Identifier: Apache-2.0
// `tofpilot sim`: the command group, and what its subcommands share.
#include "sim_cli.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <utility>

#include "tofpilot/host/format.hpp"
#include "tofpilot/sim/commands.hpp"

namespace tofpilot::sim::cli {

using host::fixed;

ProgressBar::ProgressBar(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO) != 0) {}

void ProgressBar::update(double done, double total, const std::string& label) {
  if (!enabled_ || total <= 0.0) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(100) && done < total) return;
  last_ = now;
  drawn_ = true;
  constexpr int kWidth = 30;
  const double f = std::clamp(done / total, 0.0, 1.0);
  const int filled = static_cast<int>(f * kWidth);
  std::fprintf(stderr, "\r[%s%s] %3d%% %s",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(),
               static_cast<int>(f * 100.0), label.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (enabled_ && drawn_) std::fprintf(stderr, "\r\033[K");
  drawn_ = false;
}

nlohmann::json summary_json(const FlightSummary& s, const std::string& world, std::uint64_t seed,
                            double vmax, double sim_time_s) {
  nlohmann::json j;
  j["drone_id"] = s.drone_id;
  j["world"] = world;
  j["seed"] = seed;
  j["vmax_mps"] = vmax;
  j["sim_time_s"] = sim_time_s;
  j["crashed"] = s.crashed;
  j["crash_cause"] = s.crash_cause;
  j["crash_kind"] = crash_label(s);
  j["crash_with"] = s.crash_with;
  j["crash_time_s"] = s.crashed ? nlohmann::json(s.crash_time_s) : nlohmann::json(nullptr);
  j["crash_position_m"] = s.crashed
                              ? nlohmann::json::array({s.crash_position.x, s.crash_position.y})
                              : nlohmann::json(nullptr);
  j["landing_reason"] = to_string(s.landing_reason);
  j["airborne_at_end"] = s.airborne_at_end;
  j["flight_time_s"] = s.flight_time_s;
  j["distance_m"] = s.distance_m;
  j["distance_estimate_m"] = s.distance_estimate_m;
  j["mean_speed_mps"] = s.mean_speed_mps;
  j["max_speed_mps"] = s.max_speed_mps;
  j["flow_lost_s"] = s.flow_lost_s;
  j["max_tilt_deg"] = s.max_tilt_deg;
  j["min_clearance_m"] = s.min_clearance_m;
  j["stop_distance_m"] =
      s.stop_distance_m ? nlohmann::json(*s.stop_distance_m) : nlohmann::json(nullptr);
  j["regions_reached"] = s.regions_reached;
  j["depth_frames"] = s.depth_frames;
  j["commands"] = s.commands;
  return j;
}

std::string describe(const FlightSummary& s) {
  std::ostringstream out;
  out << "drone " << s.drone_id << ": ";
  if (s.crashed) {
    out << "CRASHED at " << fixed(s.crash_time_s, 1) << " s at (" << fixed(s.crash_position.x, 2)
        << ", " << fixed(s.crash_position.y, 2) << ") into " << s.crash_cause;
  } else if (s.airborne_at_end) {
    out << "still flying when the run ended";
  } else if (s.flight_time_s > 0.0) {
    out << "landed (" << to_string(s.landing_reason) << ")";
  } else {
    out << "never took off";
  }
  out << "; flight " << fixed(s.flight_time_s, 1) << " s, " << fixed(s.distance_m, 1) << " m, mean "
      << fixed(s.mean_speed_mps, 2) << " m/s (max " << fixed(s.max_speed_mps, 2)
      << "), closest approach " << fixed(s.min_clearance_m, 2) << " m";
  if (s.stop_distance_m)
    out << ", stopped " << fixed(*s.stop_distance_m, 2) << " m before the obstacle";
  if (!s.regions_reached.empty()) {
    out << ", reached";
    for (const auto& r : s.regions_reached) out << ' ' << r;
  }
  return out.str();
}

std::string option_error(const std::string& message) {
  static const std::pair<const char*, const char*> kOptions[] = {
      {"drones:", "--drones"},
      {"tof.rate_hz:", "--tof-hz"},
      {"tof.zones_per_side:", "--zones"},
      {"tof.latency_s:", "--tof-hz"},
      {"max_time_s:", "--duration"},
  };
  for (const auto& [field, option] : kOptions) {
    if (message.rfind(field, 0) == 0) return std::string(option) + ": " + message;
  }
  return message;
}

bool load_or_report(const std::string& name_or_path, World* out) {
  try {
    *out = load_world(name_or_path);
    return true;
  } catch (const WorldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
}

void add_commands(CLI::App& app, int* exit_code) {
  CLI::App* sim = app.add_subcommand(
      "sim",
      "2-D kinematic multi-drone simulator with VL53L5CX emulation, flown by the paper policy.");
  sim->require_subcommand(1, 1);
  add_run_command(sim, exit_code);
  add_sweep_command(sim, exit_code);
  add_bench_command(sim, exit_code);
  add_serve_command(sim, exit_code);
  add_worlds_command(sim, exit_code);
}

}  // namespace tofpilot::sim::cli
