// SPDX-License-Identifier: Apache-2.0
// The real flight dataset as DDS topics: records imported with `tofpilot import-dataset`,
// replayed over DDS (Cyclone) into `tofpilot avoid` (Fast DDS), its decisions recorded by
// `tofpilot record` and compared frame for frame with the golden files (paper_policy.md
// section 13). Also every record through `replay --into-avoid` (no DDS). Needs ../shared.
// Runs in tools/netns-run.
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "testing/cli_runner.hpp"
#include "testing/eventually.hpp"
#include "testing/process.hpp"

#include "tofpilot/ground/mcap.hpp"
#include "tofpilot/idl/cdr.hpp"
#include "tofpilot/onboard/tofpilot_policy.hpp"

namespace tofpilot {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::eventually;
namespace mcap = ground::mcap;

const std::filesystem::path kTofpilot = TOFPILOT_EXE;
const std::filesystem::path kDataset =
    std::filesystem::path(TOFPILOT_SHARED_DIR) / "datasets/matrix_tof";

std::map<std::uint32_t, idl::AvoidanceDecision> decisions(const mcap::File& f) {
  std::map<std::uint32_t, idl::AvoidanceDecision> out;
  for (const mcap::Message& m : f.messages) {
    if (f.channels.at(m.channel_id).topic != "tofpilot/decision") continue;
    idl::AvoidanceDecision d;
    if (idl::cdr::decode(m.data, &d).ok()) out[d.frame_seq] = d;
  }
  return out;
}

// The golden files' columns: integers equal, floats within 1e-5 (-0 equals 0).
void expect_golden(const idl::AvoidanceDecision& g, const idl::AvoidanceDecision& d,
                   const std::string& where) {
  EXPECT_EQ(d.group_count, g.group_count) << where;
  ASSERT_EQ(d.has_target, g.has_target) << where;
  if (g.has_target) {
    EXPECT_EQ(d.target_min_distance_mm, g.target_min_distance_mm) << where;
    EXPECT_EQ(d.target_top_row, g.target_top_row) << where;
    EXPECT_EQ(d.target_bottom_row, g.target_bottom_row) << where;
    EXPECT_EQ(d.target_left_col, g.target_left_col) << where;
    EXPECT_EQ(d.target_right_col, g.target_right_col) << where;
    EXPECT_EQ(d.target_pixels, g.target_pixels) << where;
    EXPECT_NEAR(d.target_mean_row, g.target_mean_row, 1e-5) << where;
    EXPECT_NEAR(d.target_mean_col, g.target_mean_col, 1e-5) << where;
  }
  EXPECT_NEAR(d.cmd_vx, g.cmd_vx, 1e-5) << where;
  EXPECT_NEAR(d.cmd_vz, g.cmd_vz, 1e-5) << where;
  EXPECT_NEAR(d.cmd_turn_raw, g.cmd_turn_raw, 1e-5) << where;
  EXPECT_NEAR(d.cmd_turn_out, g.cmd_turn_out, 1e-5) << where;
  EXPECT_NEAR(d.sp_vx_mps, g.sp_vx_mps, 1e-5) << where;
  EXPECT_NEAR(d.sp_z_m, g.sp_z_m, 1e-5) << where;
  EXPECT_NEAR(d.sp_yaw_rate_dps, g.sp_yaw_rate_dps, 1e-5) << where;
}

class DatasetReplay : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (!std::filesystem::is_directory(kDataset)) GTEST_FAIL() << "no dataset at " << kDataset;
  }
  testing::ScratchDir dir_{"dataset_replay"};
  std::string log(const std::string& name) const { return testing::slurp(dir_.path() / name); }
};

TEST_P(DatasetReplay, OverDdsIntoAvoidReproducesTheGoldenDecisionsFrameForFrame) {
  const std::string record = GetParam();
  const auto imported = dir_.path() / (std::filesystem::path(record).filename().string() + ".mcap");
  const auto imp = testing::run_command(
      kTofpilot, "import-dataset " + (kDataset / record).string() + " -o " + imported.string(),
      dir_.path());
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  const mcap::File in = mcap::File::read(imported);
  const auto golden = decisions(in);
  ASSERT_GT(golden.size(), 200U) << "golden decisions in the import";
  // Plotted without a world: the trajectory as an x-y plot (Vicon truth where recorded).
  const auto svg_path = dir_.path() / "plot.svg";
  const auto plotted = testing::run_command(
      kTofpilot, "plot " + imported.string() + " -o " + svg_path.string(), dir_.path());
  ASSERT_EQ(plotted.exit_code, 0) << plotted.err;
  const std::string svg = testing::slurp(svg_path);
  EXPECT_NE(svg.find("class=\"fp-track\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"fp-zone\""), std::string::npos);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");

  auto avoid = std::make_unique<ChildProcess>(kTofpilot, std::vector<std::string>{"avoid"},
                                              dir_.path() / "avoid.log");
  const auto out = dir_.path() / "decisions.mcap";
  auto rec = std::make_unique<ChildProcess>(
      kTofpilot,
      std::vector<std::string>{"record", "-o", out.string(), "--dds", "cyclone", "--topics",
                               "tofpilot/decision", "--chunk-age", "0.1"},
      dir_.path() / "record.log");
  ASSERT_TRUE(eventually([&] {
    return log("record.log").find("tofpilot/decision: 1 writer matched") != std::string::npos;
  })) << log("record.log")
      << log("avoid.log");
  // 10x: about 150 frames and 140 states a second; the replayer waits for avoid's readers.
  const auto rep =
      testing::run_command(kTofpilot,
                           "replay " + imported.string() +
                               " --dds cyclone --rate 10 --topics tofpilot/depth,tofpilot/state",
                           dir_.path());
  ASSERT_EQ(rep.exit_code, 0) << rep.err << rep.out;
  // The recorder flushes a chunk every 0.1 s: read the file while it records.
  ASSERT_TRUE(
      eventually([&] { return decisions(mcap::File::read(out)).size() >= golden.size(); }, 10s))
      << decisions(mcap::File::read(out)).size() << " of " << golden.size() << " decisions\n"
      << log("avoid.log");
  rec->signal(SIGINT);
  ASSERT_TRUE(rec->wait_for_exit(10s));
  avoid->signal(SIGINT);
  ASSERT_TRUE(avoid->wait_for_exit(10s));
  const auto ours = decisions(mcap::File::read(out));
  ASSERT_EQ(ours.size(), golden.size());
  for (const auto& [seq, g] : golden) {
    ASSERT_EQ(ours.count(seq), 1U) << "frame " << seq;
    expect_golden(g, ours.at(seq), record + " frame " + std::to_string(seq));
  }
}

// A braking record, a yaw record, the chair (dead ends) and the person walking past; every
// record with TOFPILOT_DATASET_ALL=1 (about 3 minutes).
std::vector<std::string> records() {
  if (std::getenv("TOFPILOT_DATASET_ALL") == nullptr) {
    return {"Approach/A0", "Rotate/R0", "Object/O4", "Object/O16"};
  }
  std::vector<std::string> all;
  for (const auto& group : std::filesystem::directory_iterator(kDataset)) {
    if (!group.is_directory()) continue;
    for (const auto& rec : std::filesystem::directory_iterator(group.path())) {
      if (rec.is_directory()) {
        all.push_back(group.path().filename().string() + "/" + rec.path().filename().string());
      }
    }
  }
  std::sort(all.begin(), all.end());
  return all;
}

INSTANTIATE_TEST_SUITE_P(Records, DatasetReplay, ::testing::ValuesIn(records()),
                         [](const auto& param_info) {
                           return std::filesystem::path(param_info.param).filename().string();
                         });

TEST(DatasetIntoAvoid, EveryRecordReproducesItsGoldenFile) {
  ASSERT_TRUE(std::filesystem::is_directory(kDataset)) << kDataset;
  const testing::ScratchDir dir("dataset_into_avoid");
  std::size_t records = 0;
  std::uint64_t frames = 0;
  for (const auto& group : std::filesystem::directory_iterator(kDataset)) {
    if (!group.is_directory()) continue;
    for (const auto& rec : std::filesystem::directory_iterator(group.path())) {
      if (!rec.is_directory()) continue;
      const auto file = dir.path() / (rec.path().filename().string() + ".mcap");
      const auto imp = testing::run_command(
          kTofpilot, "import-dataset " + rec.path().string() + " -o " + file.string(), dir.path());
      ASSERT_EQ(imp.exit_code, 0) << imp.err;
      const auto r = testing::run_command(
          kTofpilot, "replay " + file.string() + " --into-avoid --json", dir.path());
      EXPECT_EQ(r.exit_code, 0) << rec.path() << ": " << r.out;
      const auto j = nlohmann::json::parse(r.out);
      EXPECT_TRUE(j["golden"].get<bool>()) << rec.path();
      EXPECT_EQ(j["differing"], 0) << rec.path() << ": " << r.out;
      EXPECT_EQ(j["compared"], j["frames"]) << rec.path();
      frames += j["compared"].get<std::uint64_t>();
      ++records;
    }
  }
  EXPECT_EQ(records, 42U);
  EXPECT_EQ(frames, 22605U);  // every frame of the dataset (docs/dataset.md)
}

// The sanity check for the tofpilot policy on real flights: every frame where it
// commands forward speed above the recorded (original firmware) decision while a valid zone
// is nearer than 0.5 m. Each one must have a reason: the drone low (take-off, landing, on the
// floor: the near zone is floor), or it could still stop within the free path it saw ahead
// (hard brake, reaction time and margin as in TofpilotParams).
TEST(DatasetIntoAvoid, TofpilotIsFasterNearSomethingOnlyWhereItCanStopOrIsOnTheFloor) {
  ASSERT_TRUE(std::filesystem::is_directory(kDataset)) << kDataset;
  const testing::ScratchDir dir("dataset_into_avoid_tofpilot");
  const onboard::TofpilotParams params;
  constexpr double kLowM = 0.25;  // taking off, landing or on the floor: the floor fills the view
  std::uint64_t frames = 0, near = 0, faster = 0, low = 0, stoppable = 0;
  for (const auto& group : std::filesystem::directory_iterator(kDataset)) {
    if (!group.is_directory()) continue;
    for (const auto& rec : std::filesystem::directory_iterator(group.path())) {
      if (!rec.is_directory()) continue;
      const auto file = dir.path() / (rec.path().filename().string() + ".mcap");
      ASSERT_EQ(testing::run_command(
                    kTofpilot, "import-dataset " + rec.path().string() + " -o " + file.string(),
                    dir.path())
                    .exit_code,
                0);
      const auto r = testing::run_command(
          kTofpilot,
          "replay " + file.string() + " --into-avoid --policy tofpilot --json --list 100000",
          dir.path());
      const auto j = nlohmann::json::parse(r.out);
      EXPECT_EQ(r.exit_code, j["faster_near"].get<std::uint64_t>() == 0 ? 0 : 1) << rec.path();
      EXPECT_EQ(j["compared"], j["frames"]) << rec.path();
      ASSERT_EQ(j["faster_near_listed"].size(), j["faster_near"].get<std::size_t>());
      frames += j["compared"].get<std::uint64_t>();
      near += j["near_frames"].get<std::uint64_t>();
      for (const auto& f : j["faster_near_listed"]) {
        ++faster;
        const double v = f["ours_vx_mps"].get<double>();
        EXPECT_GT(v, f["recorded_vx_mps"].get<double>());
        EXPECT_LT(f["nearest_mm"].get<int>(), 500);
        if (f["height_m"].get<double>() < kLowM) {
          ++low;
          continue;
        }
        const double free_m = f["ours_free_ahead_mm"].get<double>() * 1e-3;
        const double stop_m = v * static_cast<double>(params.reaction_s) +
                              v * v / (2.0 * static_cast<double>(params.hard_brake_mps2));
        EXPECT_LE(stop_m, free_m - static_cast<double>(params.stop_margin_m) + 1e-3)
            << rec.path() << " frame " << f["frame_seq"] << ": " << f.dump();
        ++stoppable;
      }
    }
  }
  EXPECT_EQ(frames, 22605U);
  EXPECT_GT(near, 0U);
  // For the record (the closing note reports them).
  std::cout << "tofpilot on the dataset: " << frames << " frames, " << near
            << " with a valid zone nearer than 0.5 m, " << faster
            << " faster than the recorded decision: " << low << " low (floor), " << stoppable
            << " within what it can stop for\n";
}

// Regression (issue 14): a failed import overwrote a good output with an empty file that
// `inspect` called valid, and 1e300 in a state file became +inf in the recording with exit 0.
// Now the output is written under another name and renamed only when complete, and a value
// that does not fit the message is refused naming the file and line (exit 2).
TEST(DatasetImport, AFailedImportLeavesTheGoodFileAndOutOfRangeValuesAreRefused) {
  const testing::ScratchDir dir("dataset_import_bad");
  const std::filesystem::path record = dir.path() / "O4";  // a scratch copy, edited below
  std::filesystem::copy(kDataset / "Object" / "O4", record);
  const auto out = dir.path() / "flight.mcap";
  const auto good = testing::run_command(
      kTofpilot, "import-dataset " + record.string() + " -o " + out.string(), dir.path());
  ASSERT_EQ(good.exit_code, 0) << good.err;
  const std::string before = testing::slurp(out);
  // Line 3 of the state file gets x = 1e300 (fits a double, not the message's float).
  const auto state = record / "state_Crazyflie_group00.csv";
  std::string text = testing::slurp(state);
  const std::size_t line3 = text.find('\n', text.find('\n') + 1) + 1;
  const std::size_t comma = text.find(',', line3);
  text.replace(comma + 1, text.find(',', comma + 1) - comma - 1, "1e300");
  std::ofstream(state, std::ios::trunc) << text;
  const auto bad = testing::run_command(
      kTofpilot, "import-dataset " + record.string() + " -o " + out.string(), dir.path());
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("state_Crazyflie_group00.csv:3"), std::string::npos) << bad.err;
  EXPECT_EQ(testing::slurp(out), before) << "the good file was touched";
  EXPECT_FALSE(std::filesystem::exists(out.string() + ".partial"));
  const auto inspected =
      testing::run_command(kTofpilot, "inspect " + out.string() + " --json", dir.path());
  EXPECT_EQ(inspected.exit_code, 0) << inspected.err;
}

}  // namespace
}  // namespace tofpilot
