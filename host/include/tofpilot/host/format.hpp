// SPDX-License-Identifier: Apache-2.0
// Numbers and files for command output.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>

namespace tofpilot::host {

/// `v` with exactly `decimals` decimals ("%.*f").
[[nodiscard]] std::string fixed(double v, int decimals);
/// `v` in the shortest of fixed and exponent form, 6 significant digits ("%g": 0.5, 1e+06), as
/// a command line or a message gives it back.
[[nodiscard]] std::string shortest(double v);
/// The whole file as bytes; "" when it cannot be read.
[[nodiscard]] std::string read_file(const std::filesystem::path& path);
/// Writes `text` to `path` (checked after close, so a failed flush counts); false, and
/// "error: cannot write <path>" said on `err`, if that fails.
bool write_file(const std::filesystem::path& path, const std::string& text, std::ostream& err);

}  // namespace tofpilot::host
