// SPDX-License-Identifier: Apache-2.0
// Comma-separated files with a header line (the dataset's state, Vicon and golden files):
// rows of fields, each with its 1-based line number; errors name the file and line.
#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tofpilot/host/error.hpp"

namespace tofpilot::dataset {

/// Bad input: what() names the file and the 1-based line ("O4/state_Vicon.csv:12: ...").
class DatasetError : public Error {
 public:
  using Error::Error;
};

/// The fields of one line, split at every comma (no quoting: the dataset has none). A trailing
/// comma gives a trailing empty field.
[[nodiscard]] std::vector<std::string> split_csv_line(std::string_view line);

struct CsvTable {
  std::string name;  ///< as shown in errors
  std::vector<std::string> header;
  std::vector<std::pair<std::size_t, std::vector<std::string>>> rows;  ///< (line, fields)

  /// @throws DatasetError naming `name` and `line`.
  [[noreturn]] void fail(std::size_t line, const std::string& what) const;
  /// The index of column `col`. @throws DatasetError if the header has none.
  [[nodiscard]] std::size_t column(const std::string& col) const;
  /// Field `col` of `row` (at `line`) as a finite number that fits a 32-bit float (where
  /// every dataset value goes). @throws DatasetError otherwise.
  [[nodiscard]] double number(std::size_t line, const std::vector<std::string>& row,
                              std::size_t col) const;
};

/// Reads `path` (CRLF accepted, blank lines skipped); `shown` names it in errors.
/// @throws DatasetError for an unreadable or empty file or a row whose field count differs
/// from the header's.
[[nodiscard]] CsvTable read_csv_table(const std::filesystem::path& path, std::string_view shown);

}  // namespace tofpilot::dataset
