// SPDX-License-Identifier: Apache-2.0
// `tofpilot sim sweep`: the paper's reliability test, many flights per speed.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sim_cli.hpp"

#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/sim/config_error.hpp"
#include "tofpilot/sim/plot.hpp"
#include "tofpilot/sim/runner.hpp"

namespace tofpilot::sim::cli {
namespace {

using host::fixed;
using host::kExitRuntime;
using host::kExitUsage;
using host::write_file;

struct SweepArgs {
  std::string world;
  std::string vmax_list = "0.5,1,1.5,2";
  int flights = 20;
  int jobs = 1;
  std::uint64_t seed = 7;
  double duration = NAN;
  std::string format = "table";
  bool json = false;
  std::string plot;
};

bool parse_speeds(const std::string& text, std::vector<double>* out, std::string* bad) {
  // Every comma separates two speeds: "1,2," and ",1" have an empty item.
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    // The same range as `sim run --vmax`.
    if (item.empty() || end == item.c_str() || *end != '\0' || !(v >= 0.05) || v > 5.0) {
      *bad = item;
      return false;
    }
    out->push_back(v);
    if (comma == std::string::npos) return true;
    start = comma + 1;
  }
}

int run_sweep_command(const SweepArgs& a) {
  World world;
  if (!load_or_report(a.world, &world)) return kExitUsage;
  SweepOptions options;
  options.vmax_mps.clear();
  std::string bad;
  if (!parse_speeds(a.vmax_list, &options.vmax_mps, &bad)) {
    std::cerr << "error: --vmax: '" << bad
              << "' is not a speed in m/s between 0.05 and 5 (expected a comma-separated list "
                 "such as 0.5,1,1.5,2)\n";
    return kExitUsage;
  }
  options.flights = a.flights;
  options.jobs = a.jobs;
  options.base_seed = a.seed;
  if (!std::isnan(a.duration)) options.duration_s = a.duration;
  const bool json = a.json || a.format == "json";
  std::vector<SweepRow> rows;
  try {
    ProgressBar bar(!json);
    rows = run_sweep(world, options, [&](int done, int total) {
      bar.update(done, total, std::to_string(done) + " / " + std::to_string(total) + " flights");
    });
  } catch (const ConfigError& e) {
    std::cerr << "error: " << option_error(e.what()) << "\n";
    return kExitUsage;
  }
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : rows) {
      std::map<std::string, int> causes;
      for (const auto& c : r.crash_causes) ++causes[c];
      out.push_back({{"world", world.name},
                     {"vmax_mps", r.vmax_mps},
                     {"flights", r.flights},
                     {"crash_free", r.crash_free},
                     {"crashes", r.crashes},
                     {"crash_free_rate", r.crash_free_rate},
                     {"mean_flight_time_s", r.mean_flight_time_s},
                     {"mean_distance_m", r.mean_distance_m},
                     {"mean_time_until_crash_s", r.mean_time_until_crash_s},
                     {"mean_distance_until_crash_m", r.mean_distance_until_crash_m},
                     // No crash: the until-crash figures are the totals, a lower bound.
                     {"until_crash_lower_bound", r.crashes == 0},
                     {"mean_flight_time_ok_s", r.mean_flight_time_ok_s},
                     {"mean_distance_ok_m", r.mean_distance_ok_m},
                     {"crash_causes", causes}});
    }
    std::cout << out.dump(2) << "\n";
  } else if (a.format == "csv") {
    std::cout << "world,vmax_mps,flights,crash_free,crashes,crash_free_rate,mean_flight_time_s,"
                 "mean_distance_m,mean_time_until_crash_s,mean_distance_until_crash_m,"
                 "until_crash_lower_bound,mean_flight_time_ok_s,mean_distance_ok_m\n";
    for (const auto& r : rows) {
      std::cout << world.name << ',' << r.vmax_mps << ',' << r.flights << ',' << r.crash_free << ','
                << r.crashes << ',' << fixed(r.crash_free_rate, 3) << ','
                << fixed(r.mean_flight_time_s, 1) << ',' << fixed(r.mean_distance_m, 1) << ','
                << fixed(r.mean_time_until_crash_s, 1) << ','
                << fixed(r.mean_distance_until_crash_m, 1) << ','
                << (r.crashes == 0 ? "true" : "false") << ',' << fixed(r.mean_flight_time_ok_s, 1)
                << ',' << fixed(r.mean_distance_ok_m, 1) << "\n";
    }
  } else {
    std::printf("%-8s %7s %10s %10s %10s %12s %12s  %s\n", "vmax", "flights", "crash-free",
                "time [s]", "dist [m]", "t/crash [s]", "d/crash [m]", "crash causes");
    for (const auto& r : rows) {
      std::map<std::string, int> causes;
      for (const auto& c : r.crash_causes) ++causes[c];
      std::string cause_text;
      for (const auto& [k, n] : causes)
        cause_text += (cause_text.empty() ? "" : ", ") + k + " " + std::to_string(n);
      // No crash: the until-crash columns are totals, a lower bound (">").
      const std::string bound = r.crashes == 0 ? ">" : "";
      std::printf("%-8s %7d %9.0f%% %10.1f %10.1f %12s %12s  %s\n",
                  (fixed(r.vmax_mps, 1) + " m/s").c_str(), r.flights, 100.0 * r.crash_free_rate,
                  r.mean_flight_time_s, r.mean_distance_m,
                  (bound + fixed(r.mean_time_until_crash_s, 1)).c_str(),
                  (bound + fixed(r.mean_distance_until_crash_m, 1)).c_str(),
                  cause_text.empty() ? "-" : cause_text.c_str());
    }
  }
  if (!a.plot.empty() && !write_file(a.plot, render_sweep_svg(world.name, rows), std::cerr)) {
    return kExitRuntime;
  }
  return 0;
}

}  // namespace

void add_sweep_command(CLI::App* sim, int* exit_code) {
  auto sweep_args = std::make_shared<SweepArgs>();
  CLI::App* sweep = sim->add_subcommand(
      "sweep", "The paper's reliability test: many flights per speed, crash-free rate and means.");
  sweep->add_option("--world", sweep_args->world, "World name or YAML file")->required();
  sweep->add_option("--vmax", sweep_args->vmax_list, "Comma-separated speeds in m/s")
      ->capture_default_str();
  sweep
      ->add_option("--flights", sweep_args->flights,
                   "Flights per speed (flight k: spawn k, seed+k)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  sweep
      ->add_option("--jobs", sweep_args->jobs,
                   "Flights run in parallel (results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sweep->add_option("--seed", sweep_args->seed, "Base seed")->capture_default_str();
  sweep
      ->add_option("--duration", sweep_args->duration,
                   "Flight time per flight in s (default: the world's)")
      ->check(CLI::Range(1.0, 86400.0));
  sweep->add_option("--format", sweep_args->format, "table, csv or json")
      ->check(CLI::IsMember({"table", "csv", "json"}))
      ->capture_default_str();
  sweep->add_flag("--json", sweep_args->json, "Same as --format json");
  sweep->add_option("--plot", sweep_args->plot, "Write an SVG bar chart like the paper's figure");
  sweep->callback([sweep_args, exit_code] { *exit_code = run_sweep_command(*sweep_args); });
}

}  // namespace tofpilot::sim::cli
