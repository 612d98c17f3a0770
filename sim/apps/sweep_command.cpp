// SPDX-License-Identifier: Apache-2.0
// `tofpilot sim sweep`: the paper's reliability test, many flights per speed.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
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
#include "tofpilot/sim/sweep_shard.hpp"

namespace tofpilot::sim::cli {
namespace {

using host::fixed;
using host::kExitRuntime;
using host::kExitUsage;
using host::read_file;
using host::write_file;

struct SweepArgs {
  std::string world;
  std::string vmax_list = "0.5,1,1.5,2";
  int flights = 20;
  int jobs = 1;
  std::uint64_t seed = 7;
  double duration = std::numeric_limits<double>::quiet_NaN();
  std::string policy = "paper";
  std::string format = "table";
  bool json = false;
  std::string plot;
  std::string shard;                  // "K/N", 1-based
  std::string output;                 // the shard file ("-" or empty: stdout)
  bool output_options_given = false;  // --format, --json or --plot
};

struct MergeArgs {
  std::vector<std::string> files;
  std::string format = "table";
  bool json = false;
  std::string plot;
};

/// "K/N" with 1 <= K <= N <= 100000, plain decimal digits; K is returned 0-based.
bool parse_shard(const std::string& text, int* index, int* count) {
  const char* const first = text.data();
  const char* const last = first + text.size();
  int k = 0, n = 0;
  const auto [slash, k_error] = std::from_chars(first, last, k);
  if (k_error != std::errc{} || slash == first || slash == last || *slash != '/') return false;
  const auto [end, n_error] = std::from_chars(slash + 1, last, n);
  if (n_error != std::errc{} || end == slash + 1 || end != last) return false;
  if (n < 1 || n > 100000 || k < 1 || k > n) return false;
  *index = k - 1;
  *count = n;
  return true;
}

/// --format, --json and --plot: the same for a sweep and for a merge of its shards.
void add_output_options(CLI::App* app, std::string* format, bool* json, std::string* plot) {
  app->add_option("--format", *format, "table, csv or json")
      ->check(CLI::IsMember({"table", "csv", "json"}))
      ->capture_default_str();
  app->add_flag("--json", *json, "Same as --format json");
  app->add_option("--plot", *plot, "Write an SVG bar chart like the paper's figure");
}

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

/// The table, CSV or JSON of a sweep (one run or merged shards), and the plot.
int print_rows(const std::string& world_name, const std::vector<SweepRow>& rows,
               const std::string& format, bool json, const std::string& plot) {
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : rows) {
      std::map<std::string, int> causes;
      for (const auto& c : r.crash_causes) ++causes[c];
      out.push_back({{"world", world_name},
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
  } else if (format == "csv") {
    std::cout << "world,vmax_mps,flights,crash_free,crashes,crash_free_rate,mean_flight_time_s,"
                 "mean_distance_m,mean_time_until_crash_s,mean_distance_until_crash_m,"
                 "until_crash_lower_bound,mean_flight_time_ok_s,mean_distance_ok_m\n";
    for (const auto& r : rows) {
      std::cout << world_name << ',' << r.vmax_mps << ',' << r.flights << ',' << r.crash_free << ','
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
  if (!plot.empty() && !write_file(plot, render_sweep_svg(world_name, rows), std::cerr)) {
    return kExitRuntime;
  }
  return 0;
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
  (void)avoid::parse_policy(a.policy, &options.policy);  // checked by the option
  if (!std::isnan(a.duration)) options.duration_s = a.duration;
  const bool sharded = !a.shard.empty();
  if (sharded && !parse_shard(a.shard, &options.shard_index, &options.shard_count)) {
    std::cerr << "error: --shard: '" << a.shard
              << "' is not K/N with 1 <= K <= N <= 100000 (e.g. 3/8: the third of eight)\n";
    return kExitUsage;
  }
  if (sharded && a.output_options_given) {
    std::cerr << "error: --shard writes a shard file (JSON for `sim sweep merge`); give "
                 "--format, --json and --plot to the merge\n";
    return kExitUsage;
  }
  if (!sharded && !a.output.empty()) {
    std::cerr << "error: --output: only with --shard (it names the shard file)\n";
    return kExitUsage;
  }
  const bool json = a.json || a.format == "json";
  try {
    ProgressBar bar(!json && !sharded);
    const auto progress = [&](int done, int total) {
      bar.update(done, total, std::to_string(done) + " / " + std::to_string(total) + " flights");
    };
    if (!sharded)
      return print_rows(world.name, run_sweep(world, options, progress), a.format, json, a.plot);
    SweepShard shard;
    shard.world = world.name;
    shard.options = options;
    shard.flights = run_sweep_flights(world, options, progress);
    bar.finish();
    const std::string doc = sweep_shard_json(shard);
    if (a.output.empty() || a.output == "-") {
      std::cout << doc;
      return 0;
    }
    return write_file(a.output, doc, std::cerr) ? 0 : kExitRuntime;
  } catch (const ConfigError& e) {
    std::cerr << "error: " << option_error(e.what()) << "\n";
    return kExitUsage;
  }
}

int run_merge_command(const MergeArgs& a) {
  std::vector<SweepShard> shards;
  for (const std::string& file : a.files) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
      std::cerr << "error: " << file << ": no such file\n";
      return kExitUsage;
    }
    try {
      shards.push_back(parse_sweep_shard(read_file(file)));
    } catch (const SweepShardError& e) {
      std::cerr << "error: " << file << ": " << e.what() << "\n";
      return kExitUsage;
    }
  }
  try {
    const MergedSweep merged = merge_sweep_shards(shards, a.files);
    return print_rows(merged.world, merged.rows, a.format, a.json || a.format == "json", a.plot);
  } catch (const SweepShardError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitUsage;
  }
}

void add_merge_command(CLI::App* sweep, int* exit_code) {
  auto args = std::make_shared<MergeArgs>();
  CLI::App* merge = sweep->add_subcommand(
      "merge",
      "Combines the shard files of one sweep (sim sweep --shard K/N --output FILE, run anywhere) "
      "into the table, CSV or JSON one unsharded run prints.");
  merge->add_option("files", args->files, "The N shard files, in any order")->required();
  add_output_options(merge, &args->format, &args->json, &args->plot);
  merge->callback([args, exit_code] { *exit_code = run_merge_command(*args); });
}

}  // namespace

void add_sweep_command(CLI::App* sim, int* exit_code) {
  auto sweep_args = std::make_shared<SweepArgs>();
  CLI::App* sweep = sim->add_subcommand(
      "sweep", "The paper's reliability test: many flights per speed, crash-free rate and means.");
  // Required unless merging (checked in the callback: CLI11 would ask it of merge too).
  sweep->add_option(
      "--world", sweep_args->world,
      "World: a bundled name, room:<seed> (a generated room) or a YAML file (required)");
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
  sweep
      ->add_option("--policy", sweep_args->policy,
                   "paper (the paper's decision tree) or tofpilot (docs/onboard.md)")
      ->check(CLI::IsMember({"paper", "tofpilot"}))
      ->capture_default_str();
  add_output_options(sweep, &sweep_args->format, &sweep_args->json, &sweep_args->plot);
  sweep
      ->add_option("--shard", sweep_args->shard,
                   "K/N: fly only the K-th of N deterministic slices (flight j of the sweep "
                   "belongs to shard j mod N + 1) and write a shard file for `sim sweep merge`")
      ->type_name("K/N");
  sweep->add_option("--output", sweep_args->output,
                    "With --shard: the shard file to write (default: stdout)");
  sweep->require_subcommand(0, 1);
  add_merge_command(sweep, exit_code);
  sweep->callback([sweep, sweep_args, exit_code] {
    if (sweep->got_subcommand("merge")) return;
    if (sweep_args->world.empty()) {
      std::cerr << "error: --world is required (or use `sim sweep merge FILE...`)\n";
      *exit_code = kExitUsage;
      return;
    }
    sweep_args->output_options_given =
        sweep->count("--format") + sweep->count("--json") + sweep->count("--plot") > 0;
    *exit_code = run_sweep_command(*sweep_args);
  });
}

}  // namespace tofpilot::sim::cli
