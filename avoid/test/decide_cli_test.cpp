// SPDX-License-Identifier: Apache-2.0
// `tofpilot decide` as a user runs it: exit codes, messages, files.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "testing/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kTofpilot = fs::path(TOFPILOT_BIN_DIR) / "tofpilot";
const fs::path kShared{TOFPILOT_SHARED_DIR};

using tofpilot::testing::CommandResult;
using tofpilot::testing::slurp;

class DecideCliTest : public ::testing::Test {
 protected:
  CommandResult run(const std::string& args) {
    return tofpilot::testing::run_command(kTofpilot, args, scratch_.path());
  }
  fs::path write(const std::string& name, const std::string& text) {
    return scratch_.write(name, text);
  }

  tofpilot::testing::ScratchDir scratch_{"tofpilot_decide"};
  const fs::path& dir_ = scratch_.path();
};

std::string frame_text(long ts, int distance) {
  std::string s = std::to_string(ts) + ",0,0\n";
  for (int z = 0; z < 64; ++z) s += std::to_string(distance) + ",1,5\n";
  return s;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::string f;
    std::istringstream ls(line);
    while (std::getline(ls, f, ',')) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

TEST_F(DecideCliTest, WritesTheGoldenFormatAndASummary) {
  const fs::path tof = kShared / "datasets/matrix_tof/Approach/A0/state_ToF.csv";
  const fs::path out = dir_ / "A0.csv";
  const CommandResult r = run("decide --tof " + tof.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("frames            339"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fear"), std::string::npos);
  const auto ours = csv_rows(slurp(out));
  const auto golden = csv_rows(slurp(kShared / "datasets/matrix_tof_golden/Approach/A0.csv"));
  ASSERT_EQ(ours.size(), golden.size());
  EXPECT_EQ(ours[0], golden[0]);  // header
  for (std::size_t i = 1; i < ours.size(); ++i) {
    ASSERT_EQ(ours[i].size(), golden[i].size()) << "row " << i;
    for (std::size_t c = 0; c < ours[i].size(); ++c) {
      if (ours[i][c].empty() || golden[i][c].empty()) {
        ASSERT_EQ(ours[i][c], golden[i][c]) << "row " << i << " col " << c;
      } else {
        ASSERT_NEAR(std::stod(ours[i][c]), std::stod(golden[i][c]), 1e-5) << "row " << i;
      }
    }
  }
}

TEST_F(DecideCliTest, WithoutOutCsvGoesToStdoutAndTheSummaryToStderr) {
  const fs::path tof = write("two.csv", frame_text(10, 300) + frame_text(77, 300));
  const CommandResult r = run("decide --tof " + tof.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = csv_rows(r.out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][0], "10");
  EXPECT_EQ(rows[2][1], "1");
  EXPECT_NE(r.err.find("frames            2"), std::string::npos) << r.err;
  EXPECT_EQ(run("decide -q --tof " + tof.string()).err, "");
}

TEST_F(DecideCliTest, BadInputFailsNamingFileAndLineAndLeavesNoOutput) {
  std::string text = frame_text(10, 300) + frame_text(77, 300);
  text.replace(text.rfind("300,1,5"), 7, "300,one,5");
  const fs::path tof = write("bad.csv", text);
  const fs::path out = dir_ / "out.csv";
  const CommandResult r = run("decide --tof " + tof.string() + " --out " + out.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(tof.string() + ":130: field 2 is not an integer: 'one'"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir_ / "out.csv.partial"));
  EXPECT_EQ(r.out, "");
}

TEST_F(DecideCliTest, TruncatedRecordFailsWithoutPartialCsvOnStdout) {
  std::string text = frame_text(10, 300) + frame_text(77, 300);
  text.resize(text.size() - 40);
  const CommandResult r = run("decide --tof " + write("short.csv", text).string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("truncated frame"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST_F(DecideCliTest, MissingFileAndUnknownPolicyAreUsageErrors) {
  CommandResult r = run("decide --tof " + (dir_ / "nope.csv").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("nope.csv"), std::string::npos) << r.err;
  const fs::path tof = write("one.csv", frame_text(10, 300));
  r = run("decide --tof " + tof.string() + " --policy fancy");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("fancy"), std::string::npos) << r.err;
  r = run("decide --tof " + tof.string() + " --out /nonexistent-dir/x.csv");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("/nonexistent-dir/x.csv"), std::string::npos) << r.err;
}

TEST_F(DecideCliTest, HelpExplainsTheCommand) {
  CommandResult r = run("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("decide"), std::string::npos);
  r = run("decide --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--tof"), std::string::npos);
  EXPECT_NE(r.out.find("--out"), std::string::npos);
  EXPECT_NE(r.out.find("--policy"), std::string::npos);
  r = run("");
  EXPECT_NE(r.exit_code, 0);  // a subcommand is required
}

}  // namespace
