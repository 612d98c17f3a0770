// SPDX-License-Identifier: Apache-2.0
// The core against the original firmware's output on every recorded frame
// (../shared/datasets/matrix_tof_golden, compared as paper_policy.md section 13 says).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tofpilot/dataset/csv_table.hpp"
#include "tofpilot/dataset/decisions.hpp"
#include "tofpilot/dataset/tof_csv.hpp"

namespace tofpilot::onboard {
namespace {

namespace fs = std::filesystem;

const fs::path kShared{TOFPILOT_SHARED_DIR};
constexpr double kFloatTolerance = 1e-5;
constexpr std::size_t kColumns = 18;
// Integer columns; the rest are float32 printed with %.6g.
constexpr bool kIsInteger[kColumns] = {true,  true,  true,  true,  true,  true,
                                       true,  true,  false, false, true,  false,
                                       false, false, false, false, false, false};

using dataset::format_decision_row;
using dataset::kDecisionCsvHeader;
using dataset::read_tof_csv;
using dataset::run_core;
using dataset::split_csv_line;
using dataset::TofRecordFrame;

struct Record {
  std::string group;
  std::string name;
};

std::vector<Record> all_records() {
  std::vector<Record> records;
  const fs::path golden = kShared / "datasets/matrix_tof_golden";
  if (!fs::is_directory(golden)) return records;
  for (const auto& g : fs::directory_iterator(golden)) {
    if (!g.is_directory()) continue;
    for (const auto& f : fs::directory_iterator(g.path())) {
      if (f.path().extension() == ".csv") {
        records.push_back({g.path().filename().string(), f.path().stem().string()});
      }
    }
  }
  std::sort(records.begin(), records.end(), [](const Record& a, const Record& b) {
    return a.group != b.group ? a.group < b.group : a.name < b.name;
  });
  return records;
}

// Compares one of our rows with the golden row; returns "" or a description.
std::string compare_rows(const std::string& ours, const std::string& golden) {
  const auto a = split_csv_line(ours);
  const auto b = split_csv_line(golden);
  if (a.size() != kColumns || b.size() != kColumns) return "column count differs";
  const auto header = split_csv_line(kDecisionCsvHeader);
  for (std::size_t c = 0; c < kColumns; ++c) {
    if (a[c].empty() || b[c].empty()) {
      if (a[c].empty() != b[c].empty()) return header[c] + ": '" + a[c] + "' vs '" + b[c] + "'";
      continue;
    }
    if (kIsInteger[c]) {
      if (std::stoll(a[c]) != std::stoll(b[c])) return header[c] + ": " + a[c] + " vs " + b[c];
    } else if (std::fabs(std::stod(a[c]) - std::stod(b[c])) > kFloatTolerance) {
      return header[c] + ": " + a[c] + " vs " + b[c];  // -0 == 0 numerically
    }
  }
  return "";
}

struct GoldenTotals {
  std::size_t records = 0;
  std::size_t rows = 0;
  std::size_t matched = 0;
  std::size_t byte_identical = 0;
};
GoldenTotals g_totals;

class GoldenTest : public ::testing::TestWithParam<Record> {};

TEST_P(GoldenTest, EveryFrameMatchesTheOriginalFirmware) {
  const Record& r = GetParam();
  const auto frames =
      read_tof_csv(kShared / "datasets/matrix_tof" / r.group / r.name / "state_ToF.csv");
  std::ifstream golden(kShared / "datasets/matrix_tof_golden" / r.group / (r.name + ".csv"));
  ASSERT_TRUE(golden) << "cannot open golden file of " << r.name;
  std::string line;
  std::getline(golden, line);
  ASSERT_EQ(line, kDecisionCsvHeader);
  std::vector<std::string> expected;
  while (std::getline(golden, line)) expected.push_back(line);
  ASSERT_EQ(frames.size(), expected.size()) << "row count of " << r.name;

  std::size_t matched = 0;
  std::size_t identical = 0;
  std::size_t reported = 0;
  (void)run_core(frames, AvoidanceParams{},
                 [&](const TofRecordFrame& f, std::size_t i, const FrameDecision& d) {
                   const std::string ours = format_decision_row(f.timestamp_ms, i, d);
                   const std::string diff = compare_rows(ours, expected[i]);
                   if (diff.empty()) {
                     ++matched;
                   } else if (reported++ < 5) {
                     ADD_FAILURE() << r.group << "/" << r.name << " frame " << i << ": " << diff
                                   << "\n  ours:   " << ours << "\n  golden: " << expected[i];
                   }
                   identical += ours == expected[i] ? 1u : 0u;
                 });
  EXPECT_EQ(matched, expected.size()) << r.name;
  g_totals.records += 1;
  g_totals.rows += expected.size();
  g_totals.matched += matched;
  g_totals.byte_identical += identical;
  RecordProperty("frames", static_cast<int>(expected.size()));
  RecordProperty("byte_identical", static_cast<int>(identical));
}

std::string record_name(const ::testing::TestParamInfo<Record>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(AllRecords, GoldenTest, ::testing::ValuesIn(all_records()), record_name);

TEST(GoldenDatasetTest, AllFortyTwoRecordsArePresent) {
  const auto records = all_records();
  ASSERT_FALSE(records.empty()) << "golden files not found under " << kShared
                                << " (configure with -DTOFPILOT_SHARED_DIR=...)";
  EXPECT_EQ(records.size(), 42u);
}

// Runs after the parametrised tests in the same binary (gtest runs suites in order of
// registration when not shuffled) and prints the totals for the closing note.
class GoldenTotalsReporter : public ::testing::EmptyTestEventListener {
  void OnTestProgramEnd(const ::testing::UnitTest&) override {
    if (g_totals.records == 0) return;
    std::printf("golden: %zu records, %zu/%zu frames match, %zu byte-identical rows\n",
                g_totals.records, g_totals.matched, g_totals.rows, g_totals.byte_identical);
  }
};

const bool kReporterInstalled = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new GoldenTotalsReporter);
  return true;
}();

}  // namespace
}  // namespace tofpilot::onboard
