// SPDX-License-Identifier: Apache-2.0
// `tofpilot decide`: run the avoidance core over a recorded state_ToF.csv.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <ostream>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>

#include "tofpilot/avoid/commands.hpp"
#include "tofpilot/dataset/decisions.hpp"
#include "tofpilot/dataset/tof_csv.hpp"
#include "tofpilot/host/exit_codes.hpp"

namespace tofpilot::avoid::cli {
namespace {

using dataset::DecideSummary;
using dataset::TofRecordFrame;

struct DecideOptions {
  std::filesystem::path tof_csv;
  std::filesystem::path out_csv;  // empty: CSV to `out`
  std::string policy = "paper";
  bool quiet = false;
};

/// Human-readable summary (several lines).
void print_summary(std::ostream& os, const std::string& source, const DecideSummary& s) {
  const auto pct = [&](std::size_t n) {
    char buf[16];
    std::snprintf(
        buf, sizeof buf, "%5.1f%%",
        s.frames == 0 ? 0.0 : 100.0 * static_cast<double>(n) / static_cast<double>(s.frames));
    return std::string(buf);
  };
  os << "decide: " << source << "\n";
  os << "  frames            " << s.frames << "\n";
  os << "  with a target     " << s.targets << " (" << pct(s.targets) << ")\n";
  os << "  dead-end override " << s.dead_end_overrides << " (" << pct(s.dead_end_overrides)
     << ")\n";
  os << "  branches:\n";
  for (std::uint8_t b = 0; b < onboard::kBranchCount; ++b) {
    const std::size_t n = s.branch_frames[b];
    char name[24];
    std::snprintf(name, sizeof name, "%-14s", onboard::to_string(static_cast<onboard::Branch>(b)));
    os << "    " << name << " " << n << " (" << pct(n) << ")\n";
  }
}

int run_decide(const DecideOptions& options, std::ostream& out, std::ostream& err) {
  if (options.policy != "paper") {
    err << "tofpilot decide: error: unknown policy '" << options.policy << "' (available: paper)\n";
    return host::kExitUsage;
  }
  std::vector<TofRecordFrame> frames;
  try {
    frames = dataset::read_tof_csv(options.tof_csv);
  } catch (const dataset::TofCsvError& e) {
    err << "tofpilot decide: error: " << e.what() << "\n";
    return host::kExitRuntime;
  }

  // Write to a temporary file beside the target and rename at the end, so a failed run
  // never leaves a plausible-looking partial file behind.
  std::ofstream file;
  std::filesystem::path tmp;
  if (!options.out_csv.empty()) {
    tmp = options.out_csv;
    tmp += ".partial";
    file.open(tmp, std::ios::binary | std::ios::trunc);
    if (!file) {
      err << "tofpilot decide: error: " << options.out_csv.string() << ": cannot open for writing: "
          << std::error_code(errno, std::generic_category()).message() << "\n";
      return host::kExitRuntime;
    }
  }
  std::ostream& csv = options.out_csv.empty() ? out : file;
  csv << dataset::kDecisionCsvHeader << '\n';
  const DecideSummary summary = dataset::run_core(
      frames, onboard::AvoidanceParams{},
      [&](const TofRecordFrame& f, std::size_t i, const onboard::FrameDecision& d) {
        csv << dataset::format_decision_row(f.timestamp_ms, i, d) << '\n';
      });
  csv.flush();
  if (!csv) {
    err << "tofpilot decide: error: "
        << (options.out_csv.empty() ? std::string("standard output") : tmp.string())
        << ": write failed\n";
    if (!tmp.empty()) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
    }
    return host::kExitRuntime;
  }
  if (!tmp.empty()) {
    file.close();
    std::error_code ec;
    std::filesystem::rename(tmp, options.out_csv, ec);
    if (ec) {
      err << "tofpilot decide: error: cannot move " << tmp.string() << " to "
          << options.out_csv.string() << ": " << ec.message() << "\n";
      std::filesystem::remove(tmp, ec);
      return host::kExitRuntime;
    }
  }
  if (!options.quiet) {
    // With CSV on stdout the summary goes to stderr, so the CSV stays machine-readable.
    print_summary(options.out_csv.empty() ? err : out, options.tof_csv.string(), summary);
  }
  return 0;
}

}  // namespace

void add_decide_command(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<DecideOptions>();
  CLI::App* cmd = app.add_subcommand(
      "decide",
      "Run the avoidance core frame by frame over a recorded state_ToF.csv and write one row "
      "per frame (the golden files' format: groups, selected target, commands, setpoint)");
  cmd->add_option("--tof", options->tof_csv,
                  "Record in the dataset's state_ToF.csv format (65-line frames)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", options->out_csv,
                  "Write the decisions CSV here (default: standard output; the summary then "
                  "goes to standard error)");
  cmd->add_option("--policy", options->policy, "Decision policy")
      ->check(CLI::IsMember({"paper"}))
      ->default_str("paper");
  cmd->add_flag("-q,--quiet", options->quiet, "Do not print the summary");
  cmd->footer(
      "State starts fresh (as right after take-off: height 0.6 m, vx 0, empty turn history) "
      "and is kept across frames.\nExample: tofpilot decide --tof "
      "../shared/datasets/matrix_tof/Approach/A0/state_ToF.csv --out A0_decisions.csv");
  cmd->callback([options, exit_code] { *exit_code = run_decide(*options, std::cout, std::cerr); });
}

}  // namespace tofpilot::avoid::cli
