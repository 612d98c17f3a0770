// SPDX-License-Identifier: Apache-2.0
// Every numeric option of every `tofpilot` subcommand refuses values that would switch a
// failsafe off or mean something else than written: NaN, infinities, overflow to infinity, and
// negative or non-decimal whole numbers. The tree is walked, so an option added tomorrow is
// covered without touching this test.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tofpilot/cli/app.hpp"
#include "tofpilot/host/cli_numbers.hpp"
#include "tofpilot/host/exit_codes.hpp"

namespace {

using tofpilot::host::cli::number_kind;
using tofpilot::host::cli::NumberKind;

constexpr int kNotRun = -12345;  // what exit_code holds while no command has run

struct NumericOption {
  std::vector<std::string> path;  // subcommand names from the top
  std::string flag;               // "--rate", "-r", or "" for a positional
  NumberKind kind;
  int values;  // how many values one use of the option takes
};

void collect(CLI::App& app, std::vector<std::string> path, std::vector<NumericOption>* out) {
  for (CLI::Option* o : app.get_options()) {
    const NumberKind kind = number_kind(*o);
    if (kind == NumberKind::kNone) continue;
    std::string flag;
    if (!o->get_lnames().empty()) {
      flag = "--" + o->get_lnames().front();
    } else if (!o->get_snames().empty()) {
      flag = "-" + o->get_snames().front();
    }
    out->push_back({path, flag, kind, std::max(1, o->get_expected_min())});
  }
  for (CLI::App* sub : app.get_subcommands({})) {
    auto p = path;
    p.push_back(sub->get_name());
    collect(*sub, p, out);
  }
}

std::vector<NumericOption> every_numeric_option() {
  CLI::App app;
  int exit_code = kNotRun;
  tofpilot::cli::build_app(app, &exit_code);
  std::vector<NumericOption> out;
  collect(app, {}, &out);
  return out;
}

std::string joined(const std::vector<std::string>& args) {
  std::string s = "tofpilot";
  for (const auto& a : args) s += " " + a;
  return s;
}

/// The CLI11 error `args` give on a fresh tree ("ValidationError", "RequiredError", ...), or ""
/// if they parse. (A subcommand with required arguments must fail on the bad value itself, not
/// on what is missing.)
std::string parse_error(const std::vector<std::string>& args) {
  CLI::App app;
  int exit_code = kNotRun;
  tofpilot::cli::build_app(app, &exit_code);
  std::vector<std::string> argv_text{"tofpilot"};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<const char*> argv;
  for (const auto& a : argv_text) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return e.get_name();
  }
  return "";
}

/// Parses `args` on a fresh tree: the exit status run() gives, and whether a command ran.
int parse_status(const std::vector<std::string>& args, bool* command_ran) {
  CLI::App app;
  int exit_code = kNotRun;
  tofpilot::cli::build_app(app, &exit_code);
  std::vector<std::string> argv_text{"tofpilot"};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  // CLI11 prints the usage error on stderr; keep the test log readable.
  std::cerr.flush();
  const int saved = ::dup(STDERR_FILENO);
  const int null_fd = ::open("/dev/null", O_WRONLY);
  ::dup2(null_fd, STDERR_FILENO);
  const int status =
      tofpilot::cli::run(app, static_cast<int>(argv.size()), argv.data(), &exit_code);
  std::cerr.flush();
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  ::close(null_fd);
  *command_ran = exit_code != kNotRun;
  return status;
}

std::vector<std::string> bad_values(NumberKind kind) {
  switch (kind) {
    case NumberKind::kFloat: return {"nan", "NaN", "-nan", "inf", "-inf", "infinity", "1e999"};
    case NumberKind::kUnsigned: return {"-1", "-0", "nan", "1.5", "0x10", "010x", ""};
    case NumberKind::kSigned: return {"nan", "1.5", "0x10", "--1", ""};
    case NumberKind::kNone: break;
  }
  return {};
}

TEST(NumericOptions, TheWalkFindsTheFailsafeOptionsTheIssueNamed) {
  const auto options = every_numeric_option();
  const auto has = [&](std::vector<std::string> path, const std::string& flag, NumberKind kind) {
    for (const auto& o : options) {
      if (o.path == path && o.flag == flag && o.kind == kind) return true;
    }
    return false;
  };
  EXPECT_TRUE(has({"sim", "serve"}, "--land-after", NumberKind::kFloat));
  EXPECT_TRUE(has({"sim", "serve"}, "--hold-after", NumberKind::kFloat));
  EXPECT_TRUE(has({"sim", "serve"}, "--rate", NumberKind::kFloat));
  EXPECT_TRUE(has({"sim", "run"}, "--vmax", NumberKind::kFloat));
  EXPECT_TRUE(has({"record"}, "--duration", NumberKind::kFloat));
  EXPECT_TRUE(has({"ground", "takeoff"}, "--height", NumberKind::kFloat));
  EXPECT_TRUE(has({"replay"}, "--rate", NumberKind::kFloat));
  EXPECT_TRUE(has({"topic", "pub"}, "--rate", NumberKind::kFloat));
  EXPECT_TRUE(has({"topic", "pub"}, "--times", NumberKind::kUnsigned));
  EXPECT_GT(options.size(), 100u) << "the walk should reach every subcommand";
}

TEST(NumericOptions, EveryNumericOptionRefusesNonFiniteAndMalformedValues) {
  int checked = 0;
  for (const NumericOption& o : every_numeric_option()) {
    for (const std::string& value : bad_values(o.kind)) {
      std::vector<std::string> args = o.path;
      if (!o.flag.empty()) args.push_back(o.flag);
      for (int i = 0; i < o.values; ++i) args.push_back(value);
      bool ran = false;
      const int status = parse_status(args, &ran);
      EXPECT_EQ(status, tofpilot::host::kExitUsage) << joined(args);
      EXPECT_FALSE(ran) << joined(args) << " ran the command";
      const std::string error = parse_error(args);
      EXPECT_TRUE(error == "ValidationError" || error == "ConversionError")
          << joined(args) << ": refused for another reason (" << error << ")";
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

TEST(NumericOptions, PlainNumbersStillPass) {
  using tofpilot::host::cli::number_problem;
  for (const char* ok : {"0", "1", "0.5", "-2.5", "1e3", "+3", ".5", "1e-300"}) {
    EXPECT_EQ(number_problem(NumberKind::kFloat, ok), "") << ok;
  }
  for (const char* ok : {"0", "7", "+7", "18446744073709551615"}) {
    EXPECT_EQ(number_problem(NumberKind::kUnsigned, ok), "") << ok;
  }
  for (const char* ok : {"0", "-7", "+7"}) {
    EXPECT_EQ(number_problem(NumberKind::kSigned, ok), "") << ok;
  }
}

TEST(NumericOptions, HelpAndVersionExitZeroUsageErrorsExitTwo) {
  bool ran = false;
  EXPECT_EQ(parse_status({"--version"}, &ran), 0);
  EXPECT_EQ(parse_status({"sim", "run", "--help"}, &ran), 0);
  EXPECT_EQ(parse_status({"sim", "run", "--no-such-option"}, &ran), tofpilot::host::kExitUsage);
  EXPECT_EQ(parse_status({"no-such-command"}, &ran), tofpilot::host::kExitUsage);
  EXPECT_EQ(parse_status({}, &ran), tofpilot::host::kExitUsage);
  EXPECT_FALSE(ran);
}

}  // namespace
