// SPDX-License-Identifier: Apache-2.0
// The one check every numeric command-line option goes through. CLI11's own conversion takes
// "nan", "inf" and "1e999" as floats (and CLI::Range lets NaN through, since every comparison
// with NaN is false), and strtoull turns "-1" into 18446744073709551615 for a size_t. A failsafe
// option must never be switched off that way, so `tofpilot` walks every subcommand once and
// gives each numeric option this check (require_plain_numbers). For CLI code only: needs CLI11.
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

namespace tofpilot::host::cli {

/// What an option's value must look like, from the C++ type CLI11 converts it to.
enum class NumberKind { kNone, kFloat, kSigned, kUnsigned };

/// CLI11 names the target type "FLOAT", "INT" or "UINT" (also for optionals and vectors of one),
/// followed by ":" and the checks' descriptions ("FLOAT:FLOAT in [1 - 86400]").
[[nodiscard]] inline NumberKind number_kind(const CLI::Option& option) {
  if (option.get_expected_min() == 0) return NumberKind::kNone;  // a flag
  const std::string full = option.get_type_name();
  const std::string type = full.substr(0, full.find(':'));
  if (type == "FLOAT") return NumberKind::kFloat;
  if (type == "INT") return NumberKind::kSigned;
  if (type == "UINT") return NumberKind::kUnsigned;
  return NumberKind::kNone;
}

/// Empty if `text` is a plain number of that kind; otherwise why not, for the error message.
/// Integers are decimal only: strtoull would read "010" as octal 8 and "0x10" as 16.
[[nodiscard]] inline std::string number_problem(NumberKind kind, std::string_view text) {
  const auto digits_from = [&](std::size_t i) {
    if (i >= text.size()) return false;
    for (; i < text.size(); ++i) {
      if (text[i] < '0' || text[i] > '9') return false;
    }
    return true;
  };
  switch (kind) {
    case NumberKind::kNone: return {};
    case NumberKind::kUnsigned:
      if (digits_from(text.size() > 0 && text[0] == '+' ? 1 : 0)) return {};
      return "must be a whole number of 0 or more (decimal digits)";
    case NumberKind::kSigned:
      if (digits_from(text.size() > 0 && (text[0] == '-' || text[0] == '+') ? 1 : 0)) return {};
      return "must be a whole number (decimal digits, optionally signed)";
    case NumberKind::kFloat: {
      const std::string s(text);
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size()) return "must be a number";
      // strtod also reads "nan", "inf", "infinity" and overflows "1e999" to inf.
      if (!std::isfinite(v)) return "must be a finite number (NaN and infinity are refused)";
      return {};
    }
  }
  return {};
}

/// A CLI11 validator for one kind: the error names the value (CLI11 adds the option's name).
[[nodiscard]] inline CLI::Validator plain_number(NumberKind kind) {
  return CLI::Validator(
      [kind](std::string& value) -> std::string {
        const std::string problem = number_problem(kind, value);
        return problem.empty() ? std::string() : "'" + value + "' " + problem;
      },
      "", "plain number");
}

/// Gives every numeric option of `app` and of all its subcommands, at any depth, the check.
/// Returns how many options it covered (a test walks the same tree).
inline int require_plain_numbers(CLI::App& app) {
  int covered = 0;
  for (CLI::Option* option : app.get_options()) {
    const NumberKind kind = number_kind(*option);
    if (kind == NumberKind::kNone) continue;
    option->check(plain_number(kind));
    ++covered;
  }
  for (CLI::App* sub : app.get_subcommands({})) covered += require_plain_numbers(*sub);
  return covered;
}

}  // namespace tofpilot::host::cli
