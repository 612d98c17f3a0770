// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/dataset/csv_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>

namespace tofpilot::dataset {

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> out;
  if (line.empty()) return out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.emplace_back(line.substr(start));
      return out;
    }
    out.emplace_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

void CsvTable::fail(std::size_t line, const std::string& what) const {
  throw DatasetError(name + ":" + std::to_string(line) + ": " + what);
}

std::size_t CsvTable::column(const std::string& col) const {
  const auto it = std::find(header.begin(), header.end(), col);
  if (it == header.end()) fail(1, "no column '" + col + "' in the header");
  return static_cast<std::size_t>(it - header.begin());
}

double CsvTable::number(std::size_t line, const std::vector<std::string>& row,
                        std::size_t col) const {
  double v = 0;
  const std::string& s = row[col];
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
    fail(line, "column '" + header[col] + "': '" + s + "' is not a finite number");
  }
  // Everything of the dataset ends up in a 32-bit float, where 1e300 would be +inf.
  if (std::abs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
    fail(line, "column '" + header[col] + "': '" + s +
                   "' is out of range (a 32-bit float holds up to 3.4e38)");
  }
  return v;
}

CsvTable read_csv_table(const std::filesystem::path& path, std::string_view shown) {
  std::ifstream in(path);
  CsvTable csv;
  csv.name = std::string(shown);
  if (!in) throw DatasetError(csv.name + ": cannot be read");
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      csv.header = split_csv_line(line);
      continue;
    }
    if (line.empty()) continue;
    auto fields = split_csv_line(line);
    if (fields.size() != csv.header.size()) {
      csv.fail(n, std::to_string(fields.size()) + " fields, the header has " +
                      std::to_string(csv.header.size()));
    }
    csv.rows.emplace_back(n, std::move(fields));
  }
  if (n == 0) throw DatasetError(csv.name + ": empty file (expected a header line)");
  return csv;
}

}  // namespace tofpilot::dataset
