// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/dataset/tof_csv.hpp"

#include <charconv>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>
#include <system_error>

namespace tofpilot::dataset {
namespace {

constexpr std::size_t kLinesPerFrame = 65;  // header + 64 zones
constexpr std::size_t kZonesPerFrame = 64;

[[noreturn]] void fail(const std::string& name, std::size_t line, const std::string& what) {
  throw TofCsvError(name + ":" + std::to_string(line) + ": " + what);
}

// Splits "a,b,c" into exactly three integer fields; throws with the line named otherwise.
void parse_three(std::string_view text, const std::string& name, std::size_t line,
                 std::int64_t out[3]) {
  std::size_t field = 0;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string_view tok = text.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (field == 3) {
      fail(name, line,
           "expected 3 comma-separated fields, found more in '" + std::string(text) + "'");
    }
    std::int64_t value = 0;
    const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), value);
    if (tok.empty() || ec != std::errc{} || ptr != tok.data() + tok.size()) {
      fail(name, line,
           "field " + std::to_string(field + 1) + " is not an integer: '" + std::string(tok) + "'");
    }
    out[field++] = value;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (field != 3) {
    fail(name, line,
         "expected 3 comma-separated fields, found " + std::to_string(field) + " in '" +
             std::string(text) + "'");
  }
}

}  // namespace

std::vector<TofRecordFrame> parse_tof_csv(const std::string& text, const std::string& name) {
  std::vector<TofRecordFrame> frames;
  frames.reserve(text.size() / 700 + 1);  // ~10 bytes per zone line
  std::size_t line = 0;
  std::size_t pos = 0;
  TofRecordFrame current{};
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view row(text.data() + pos, end - pos);
    pos = end + 1;
    ++line;
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    if (row.empty()) {
      // Only blank lines at the very end are tolerated.
      if (text.find_first_not_of("\r\n", pos > text.size() ? text.size() : pos) ==
          std::string::npos) {
        --line;
        break;
      }
      fail(name, line, "empty line inside the file");
    }
    std::int64_t v[3];
    parse_three(row, name, line, v);
    const std::size_t slot = (line - 1) % kLinesPerFrame;
    if (slot == 0) {
      if (v[1] != 0 || v[2] != 0 || v[0] < 0) {
        fail(name, line,
             "expected a frame header '<timestamp_ms>,0,0', found '" + std::string(row) +
                 "' (frames are 65-line blocks)");
      }
      current = TofRecordFrame{};
      current.timestamp_ms = v[0];
      current.header_line = line;
      current.frame = onboard::DepthFrame::all_invalid(onboard::Resolution::k8x8);
      continue;
    }
    const std::size_t zone = slot - 1;
    if (v[0] < std::numeric_limits<std::int16_t>::min() ||
        v[0] > std::numeric_limits<std::int16_t>::max()) {
      fail(name, line,
           "distance " + std::to_string(v[0]) + " mm of zone " + std::to_string(zone) +
               " is outside int16");
    }
    if (v[1] < 0 || v[1] > 255) {
      fail(name, line,
           "nb_target " + std::to_string(v[1]) + " of zone " + std::to_string(zone) +
               " is outside 0..255");
    }
    if (v[2] < 0 || v[2] > 255) {
      fail(name, line,
           "status " + std::to_string(v[2]) + " of zone " + std::to_string(zone) +
               " is outside 0..255");
    }
    current.frame.distance_mm[zone] = static_cast<std::int16_t>(v[0]);
    current.frame.nb_target[zone] = static_cast<std::uint8_t>(v[1]);
    current.frame.status[zone] = static_cast<std::uint8_t>(v[2]);
    if (zone + 1 == kZonesPerFrame) frames.push_back(current);
  }
  if (line % kLinesPerFrame != 0) {
    fail(name, line,
         "truncated frame: the frame starting at line " + std::to_string(current.header_line) +
             " has " + std::to_string(line % kLinesPerFrame - 1) + " of 64 zone lines");
  }
  if (frames.empty()) fail(name, 0, "no frames (empty file)");
  return frames;
}

std::vector<TofRecordFrame> read_tof_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw TofCsvError(path.string() + ": cannot open: " +
                      std::error_code(errno, std::generic_category()).message());
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw TofCsvError(path.string() + ": read error");
  return parse_tof_csv(buffer.str(), path.string());
}

}  // namespace tofpilot::dataset
