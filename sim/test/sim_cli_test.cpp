// SPDX-License-Identifier: Apache-2.0
// `tofpilot sim run|sweep|bench|worlds` as a user runs them: output shapes, exit codes,
// messages and files.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include "testing/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kTofpilot = std::string(TOFPILOT_BIN_DIR) + "/tofpilot";

const std::vector<std::string> kBundledWorlds = {"hall",    "maze",    "office",  "person",
                                                 "pipe-55", "pipe-65", "pipe-75", "wall"};

using tofpilot::testing::CommandResult;
using tofpilot::testing::slurp;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    if (!l.empty()) out.push_back(l);
  }
  return out;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

class SimCliTest : public ::testing::Test {
 protected:
  CommandResult run(const std::string& args) {
    return tofpilot::testing::run_command(kTofpilot, args, scratch_.path());
  }
  fs::path write(const std::string& name, const std::string& text) {
    return scratch_.write(name, text);
  }

  tofpilot::testing::ScratchDir scratch_{"tofpilot_sim_cli"};
  const fs::path& dir_ = scratch_.path();
};

// --- sim serve / demo: option checks (no DDS traffic: refused before a participant exists) --

TEST_F(SimCliTest, ServeRefusesDeadmanOptionsThatWouldDoNothing) {
  CommandResult r = run("sim serve --world wall --hold-after 0.2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "the deadman runs only with --realtime or --rate")) << r.err;
  r = run("sim serve --world wall --rate 2 --hold-after 0.4 --land-after 0.3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--land-after 0.3: must be longer than --hold-after 0.4")) << r.err;
  r = run("sim serve --world wall --rate 2 --hold-after 0 --land-after 4");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "no deadman with --hold-after 0")) << r.err;
  r = run("sim serve --world wall --realtime --rate 2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(contains(r.err, "excludes")) << r.err;
}

TEST_F(SimCliTest, DemoRefusesMoreDronesThanSpawnsAndABadWorld) {
  CommandResult r = run("demo --world wall --drones 2 --out " + dir_.string() + "/d");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "world wall has 1 spawn point(s)")) << r.err;
  r = run("demo --world no-such-world --out " + dir_.string() + "/d");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "no-such-world")) << r.err;
}

// --- sim run -----------------------------------------------------------------------------------

TEST_F(SimCliTest, RunJsonPrintsOneObjectPerDrone) {
  const CommandResult r = run("sim run --world wall --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // no progress bar in JSON mode
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 1u) << r.out;
  const json j = json::parse(out[0]);
  for (const char* key : {"crashed", "crash_cause", "flight_time_s", "distance_m", "mean_speed_mps",
                          "min_clearance_m", "stop_distance_m", "landing_reason"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["crashed"].is_boolean());
  EXPECT_TRUE(j["crash_cause"].is_string());
  EXPECT_TRUE(j["landing_reason"].is_string());
  for (const char* key : {"flight_time_s", "distance_m", "mean_speed_mps", "min_clearance_m"}) {
    EXPECT_TRUE(j[key].is_number()) << key;
  }
  // The static braking test: 1 m/s at the board, stops in front of it, lands on the timer.
  EXPECT_EQ(j["drone_id"], 1);
  EXPECT_EQ(j["world"], "wall");
  EXPECT_EQ(j["seed"], 7);
  EXPECT_FALSE(j["crashed"].get<bool>());
  EXPECT_EQ(j["crash_cause"], "");
  EXPECT_EQ(j["landing_reason"], "flight_timer");
  EXPECT_GT(j["flight_time_s"].get<double>(), 20.0);  // the world's 20 s, plus take-off, landing
  EXPECT_LT(j["flight_time_s"].get<double>(), 30.0);
  EXPECT_GT(j["distance_m"].get<double>(), 3.0);
  EXPECT_LT(j["distance_m"].get<double>(), 5.0);  // 3.1 m to the board, plus hover drift
  EXPECT_NEAR(j["mean_speed_mps"].get<double>(),
              j["distance_m"].get<double>() / j["flight_time_s"].get<double>(), 1e-9);
  ASSERT_TRUE(j["stop_distance_m"].is_number());
  EXPECT_GT(j["stop_distance_m"].get<double>(), 0.1);
  EXPECT_LT(j["stop_distance_m"].get<double>(), 0.8);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
}

// --policy tofpilot flies the braking test too (it stops for the board: the speed it allows
// lets it stop within what it sees); an unknown policy is a usage error.
TEST_F(SimCliTest, RunFliesThePolicyItIsGiven) {
  const CommandResult r = run("sim run --world wall --policy tofpilot --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(lines(r.out).at(0));
  EXPECT_FALSE(j["crashed"].get<bool>()) << r.out;
  EXPECT_GT(j["distance_m"].get<double>(), 1.0) << "it flew";
  ASSERT_TRUE(j["stop_distance_m"].is_number()) << "it stopped before the board";
  const CommandResult paper = run("sim run --world wall --json");
  EXPECT_NE(lines(paper.out).at(0), lines(r.out).at(0)) << "not the paper policy's flight";
  const CommandResult bad = run("sim run --world wall --policy magic");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(contains(bad.err, "--policy")) << bad.err;
}

// Generated rooms (room:<seed>) are worlds like any other: the same flight twice, and a
// sweep over one; a bad seed is named. The tofpilot policy flies a short sweep in one without
// a crash (a check that can fail: room 3 holds chromed poles, bins and glass).
TEST_F(SimCliTest, GeneratedRoomsFlyLikeBundledWorlds) {
  const CommandResult a = run("sim run --world room:3 --duration 30 --policy tofpilot --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const json j = json::parse(lines(a.out).at(0));
  EXPECT_EQ(j["world"], "room:3");
  EXPECT_GT(j["distance_m"].get<double>(), 5.0) << "it flew";
  EXPECT_EQ(run("sim run --world room:3 --duration 30 --policy tofpilot --json").out, a.out);
  const CommandResult sweep =
      run("sim sweep --world room:3 --vmax 1 --flights 4 --duration 60 --policy tofpilot --json");
  ASSERT_EQ(sweep.exit_code, 0) << sweep.err;
  const json s = json::parse(sweep.out);
  EXPECT_EQ(s.at(0)["crashes"], 0) << sweep.out;
  const CommandResult bad = run("sim run --world room:three");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(contains(bad.err, "room:three")) << bad.err;
}

TEST_F(SimCliTest, RunJsonWithSeveralDrones) {
  const CommandResult r = run("sim run --world maze --drones 3 --duration 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 3u) << r.out;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const json j = json::parse(out[i]);
    EXPECT_EQ(j["drone_id"], i + 1);
    EXPECT_EQ(j["world"], "maze");
  }
}

TEST_F(SimCliTest, RunTextPrintsASummaryLinePerDrone) {
  const CommandResult r = run("sim run --world maze --drones 3 --duration 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 4u) << r.out;
  EXPECT_EQ(out[0].rfind("world maze: 3 drone(s), vmax 1.00 m/s, seed 7; ", 0), 0u) << out[0];
  for (int i = 1; i <= 3; ++i) {
    const std::string& l = out[static_cast<std::size_t>(i)];
    EXPECT_EQ(l.rfind("drone " + std::to_string(i) + ": ", 0), 0u) << l;
    EXPECT_TRUE(contains(l, "; flight ")) << l;
    EXPECT_TRUE(contains(l, " m/s (max ")) << l;
    EXPECT_TRUE(contains(l, "closest approach")) << l;
    EXPECT_TRUE(contains(l, "landed (flight_timer)") || contains(l, "CRASHED")) << l;
  }
}

TEST_F(SimCliTest, RunWithMoreDronesThanSpawnsExits2) {
  const CommandResult r = run("sim run --world wall --drones 2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(contains(r.err, "drones")) << r.err;
  EXPECT_TRUE(contains(r.err, "has only 1 spawns")) << r.err;
  EXPECT_TRUE(contains(r.err, "'wall'")) << r.err;
}

TEST_F(SimCliTest, RunWithABadWorldFileNamesFileLineAndField) {
  const fs::path world = write("bad.yaml",
                               "format: tofpilot-world/1\n"                     // 1
                               "name: bad\n"                                    // 2
                               "obstacles:\n"                                   // 3
                               "  - name: crate\n"                              // 4
                               "    box: {center: [3, 0], size: [0.5, 0.5]}\n"  // 5
                               "    z: [0, 1]\n"                                // 6
                               "    material: wood\n"                           // 7
                               "spawns:\n"                                      // 8
                               "  - position: [0, 0]\n");                       // 9
  const CommandResult r = run("sim run --world " + world.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(contains(r.err, world.string() + ":7: obstacles[0].material: ")) << r.err;
  EXPECT_TRUE(contains(r.err, "'wood'")) << r.err;
  // The sweep reads worlds the same way.
  const CommandResult s = run("sim sweep --world " + world.string() + " --flights 1");
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_TRUE(contains(s.err, world.string() + ":7: obstacles[0].material: ")) << s.err;
}

TEST_F(SimCliTest, RunWithAnUnknownWorldListsTheBundledOnes) {
  const CommandResult r = run("sim run --world atlantis");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "atlantis")) << r.err;
  for (const auto& name : kBundledWorlds) EXPECT_TRUE(contains(r.err, name)) << name;
}

TEST_F(SimCliTest, RunWritesATrajectoryPlot) {
  const fs::path svg = dir_ / "out.svg";
  const CommandResult r = run("sim run --world wall --plot " + svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "plot written to " + svg.string())) << r.out;
  ASSERT_TRUE(fs::exists(svg));
  const std::string text = slurp(svg);
  EXPECT_TRUE(contains(text, "<svg")) << text.substr(0, 200);
  EXPECT_TRUE(contains(text, "</svg>"));
  EXPECT_TRUE(contains(text, "<polyline") || contains(text, "<path")) << "no trajectory drawn";
  // JSON mode writes the plot too and keeps stdout pure JSON.
  const fs::path svg2 = dir_ / "json.svg";
  const CommandResult j = run("sim run --world wall --json --plot " + svg2.string());
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_TRUE(fs::exists(svg2));
  EXPECT_EQ(lines(j.out).size(), 1u);
  EXPECT_TRUE(json::accept(j.out)) << j.out;
  // An unwritable plot path is a runtime error.
  const CommandResult bad =
      run("sim run --world wall --plot " + (dir_ / "no/such/dir/x.svg").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_TRUE(contains(bad.err, "cannot write")) << bad.err;
}

TEST_F(SimCliTest, RunIsDeterministicForASeed) {
  const CommandResult a = run("sim run --world wall --json --seed 5");
  const CommandResult b = run("sim run --world wall --json --seed 5");
  const CommandResult c = run("sim run --world wall --json --seed 6");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
  EXPECT_EQ(json::parse(a.out)["seed"], 5);
}

TEST_F(SimCliTest, RunRejectsBadOptions) {
  EXPECT_NE(run("sim run").exit_code, 0);  // --world is required
  EXPECT_NE(run("sim run --world wall --vmax 9").exit_code, 0);
  EXPECT_NE(run("sim run --world wall --steering sideways").exit_code, 0);
}

// --- sim sweep ---------------------------------------------------------------------------------

TEST_F(SimCliTest, SweepCsv) {
  const CommandResult r = run("sim sweep --world wall --vmax 1,2 --flights 2 --format csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 3u) << r.out;
  EXPECT_EQ(out[0],
            "world,vmax_mps,flights,crash_free,crashes,crash_free_rate,mean_flight_time_s,"
            "mean_distance_m,mean_time_until_crash_s,mean_distance_until_crash_m,"
            "until_crash_lower_bound,mean_flight_time_ok_s,mean_distance_ok_m");
  EXPECT_EQ(out[1].rfind("wall,1,2,", 0), 0u) << out[1];
  EXPECT_EQ(out[2].rfind("wall,2,2,", 0), 0u) << out[2];
  for (std::size_t i = 1; i < out.size(); ++i) {
    EXPECT_EQ(std::count(out[i].begin(), out[i].end(), ','), 12) << out[i];
  }
}

TEST_F(SimCliTest, SweepJson) {
  const CommandResult r = run("sim sweep --world wall --vmax 1,2 --flights 2 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json j = json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);
  const double speeds[] = {1.0, 2.0};
  for (std::size_t i = 0; i < 2; ++i) {
    const json& row = j[i];
    EXPECT_EQ(row["world"], "wall");
    EXPECT_EQ(row["vmax_mps"].get<double>(), speeds[i]);
    EXPECT_EQ(row["flights"], 2);
    const int crash_free = row["crash_free"].get<int>();
    EXPECT_GE(crash_free, 0);
    EXPECT_LE(crash_free, 2);
    EXPECT_DOUBLE_EQ(row["crash_free_rate"].get<double>(), crash_free / 2.0);
    EXPECT_EQ(row["crashes"].get<int>(), 2 - crash_free);
    // With no crash the until-crash figures are totals: flagged as a lower bound.
    EXPECT_EQ(row["until_crash_lower_bound"].get<bool>(), crash_free == 2);
    for (const char* key :
         {"mean_flight_time_s", "mean_distance_m", "mean_time_until_crash_s",
          "mean_distance_until_crash_m", "mean_flight_time_ok_s", "mean_distance_ok_m"}) {
      EXPECT_TRUE(row[key].is_number()) << key;
    }
    EXPECT_TRUE(row["crash_causes"].is_object());
    EXPECT_GT(row["mean_flight_time_s"].get<double>(), 5.0);
  }
  // --json is the same as --format json.
  const CommandResult flag = run("sim sweep --world wall --vmax 1,2 --flights 2 --json");
  EXPECT_EQ(flag.out, r.out);
}

TEST_F(SimCliTest, SweepTable) {
  const CommandResult r = run("sim sweep --world wall --vmax 1,2 --flights 2 --format table");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 3u) << r.out;
  for (const char* col :
       {"vmax", "flights", "crash-free", "time [s]", "dist [m]", "crash causes"}) {
    EXPECT_TRUE(contains(out[0], col)) << col;
  }
  EXPECT_EQ(out[1].rfind("1.0 m/s", 0), 0u) << out[1];
  EXPECT_EQ(out[2].rfind("2.0 m/s", 0), 0u) << out[2];
  EXPECT_TRUE(contains(out[1], "%")) << out[1];
  // The default format is the table.
  EXPECT_EQ(run("sim sweep --world wall --vmax 1,2 --flights 2").out, r.out);
}

TEST_F(SimCliTest, SweepRejectsABadSpeedList) {
  const CommandResult r = run("sim sweep --world wall --vmax 1,abc --flights 2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(contains(r.err, "'abc'")) << r.err;
  EXPECT_TRUE(contains(r.err, "--vmax")) << r.err;
  EXPECT_EQ(run("sim sweep --world wall --vmax 1,,2 --flights 1").exit_code, 2);
  EXPECT_EQ(run("sim sweep --world wall --vmax -1 --flights 1").exit_code, 2);
  EXPECT_EQ(run("sim sweep --world wall --vmax 1,2, --flights 1").exit_code, 2);  // trailing comma
  EXPECT_EQ(run("sim sweep --world wall --vmax 6 --flights 1").exit_code, 2);     // beyond 5 m/s
}

TEST_F(SimCliTest, ConfigurationErrorsNameTheOption) {
  const CommandResult rate = run("sim run --world wall --tof-hz 7");
  EXPECT_EQ(rate.exit_code, 2);
  EXPECT_TRUE(contains(rate.err, "--tof-hz")) << rate.err;
  EXPECT_TRUE(contains(rate.err, "300 Hz")) << rate.err;
  const CommandResult drones = run("sim run --world wall --drones 3");
  EXPECT_EQ(drones.exit_code, 2);
  EXPECT_TRUE(contains(drones.err, "--drones")) << drones.err;
}

TEST_F(SimCliTest, SweepWritesTheBarChart) {
  const fs::path svg = dir_ / "sweep.svg";
  const CommandResult r =
      run("sim sweep --world wall --vmax 1,2 --flights 2 --format csv --plot " + svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(svg));
  const std::string text = slurp(svg);
  EXPECT_TRUE(contains(text, "<svg"));
  EXPECT_TRUE(contains(text, "</svg>"));
  EXPECT_TRUE(contains(text, "<rect")) << "no bars";
  EXPECT_TRUE(contains(text, "wall"));
}

TEST_F(SimCliTest, SweepDoesNotDependOnJobs) {
  const CommandResult one = run("sim sweep --world wall --vmax 1,2 --flights 3 --jobs 1 --json");
  const CommandResult three = run("sim sweep --world wall --vmax 1,2 --flights 3 --jobs 3 --json");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_EQ(one.out, three.out);
}

TEST_F(SimCliTest, ShardsMergedGiveTheUnshardedTableCsvAndJson) {
  // The person world at 2 and 2.5 m/s crashes now and then: causes are merged too.
  const std::string sweep = "sim sweep --world person --vmax 2,2.5 --flights 4 ";
  std::string files;
  for (int k = 3; k >= 1; --k) {  // any order
    const fs::path f = dir_ / ("shard-" + std::to_string(k) + ".json");
    const CommandResult r =
        run(sweep + "--shard " + std::to_string(k) + "/3 --output " + f.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json doc = json::parse(slurp(f));
    EXPECT_EQ(doc["format"], "tofpilot.sim.sweep-shard");
    EXPECT_EQ(doc["shard"]["index"], k);
    // Flights j = 0..7 (speed x 4 + k): shard k has those with j mod 3 = k - 1.
    EXPECT_EQ(doc["results"].size(), k == 3 ? 2u : 3u);
    for (const json& flight : doc["results"]) {
      EXPECT_EQ((flight["speed_index"].get<int>() * 4 + flight["flight"].get<int>()) % 3, k - 1);
    }
    files += " " + f.string();
  }
  int crashes = 0;
  for (const char* format : {"json", "csv", "table"}) {
    const CommandResult whole = run(sweep + "--format " + format);
    const CommandResult merged = run("sim sweep merge" + files + " --format " + format);
    ASSERT_EQ(merged.exit_code, 0) << merged.err;
    EXPECT_EQ(merged.out, whole.out) << format;
    if (std::string(format) == "json") {
      for (const json& row : json::parse(merged.out)) crashes += row["crashes"].get<int>();
    }
  }
  EXPECT_GT(crashes, 0) << "no crash: the causes were not merged";
  // Stdout without --output: the same document.
  const CommandResult out = run(sweep + "--shard 2/3");
  ASSERT_EQ(out.exit_code, 0) << out.err;
  EXPECT_EQ(out.out, slurp(dir_ / "shard-2.json"));
}

TEST_F(SimCliTest, MergeRefusesShardsThatAreNotOneWholeSweep) {
  const std::string sweep = "sim sweep --world wall --vmax 1 --flights 3 --duration 5 ";
  for (int k = 1; k <= 3; ++k) {
    const std::string f = (dir_ / ("s" + std::to_string(k) + ".json")).string();
    ASSERT_EQ(run(sweep + "--shard " + std::to_string(k) + "/3 --output " + f).exit_code, 0);
  }
  const std::string other = (dir_ / "other.json").string();
  ASSERT_EQ(run("sim sweep --world wall --vmax 1 --flights 3 --duration 5 --seed 8 --shard 3/3 "
                "--output " +
                other)
                .exit_code,
            0);
  const std::string tofpilot = (dir_ / "tofpilot.json").string();
  ASSERT_EQ(run(sweep + "--policy tofpilot --shard 3/3 --output " + tofpilot).exit_code, 0);
  const std::string s1 = (dir_ / "s1.json").string(), s2 = (dir_ / "s2.json").string();
  struct Case {
    std::string files, says;
  };
  const Case cases[] = {
      {s1 + " " + s2, "shard 3/3 is missing"},
      {s1 + " " + s2 + " " + s2, "again"},
      {s1 + " " + s2 + " " + other, "seed"},
      {s1 + " " + s2 + " " + tofpilot, "policy"},
      {s1 + " " + (dir_ / "nope.json").string(), "no such file"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run("sim sweep merge " + c.files);
    EXPECT_EQ(r.exit_code, 2) << c.files;
    EXPECT_EQ(r.out, "");
    EXPECT_TRUE(contains(r.err, c.says)) << r.err;
  }
  // A damaged file names itself and the field.
  std::string text = slurp(dir_ / "s1.json");
  text.replace(text.find("\"flight_time_s\""), 15, "\"flight_time_x\"");
  const fs::path bad = write("bad.json", text);
  const CommandResult r = run("sim sweep merge " + bad.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, bad.string())) << r.err;
  EXPECT_TRUE(contains(r.err, "results[0].flight_time_s: missing")) << r.err;
  EXPECT_EQ(run("sim sweep merge " + write("x.json", "[1,2]").string()).exit_code, 2);
  std::string unknown_policy = slurp(dir_ / "tofpilot.json");
  unknown_policy.replace(unknown_policy.find("\"tofpilot\""), 10, "\"magic\"");
  const CommandResult p = run("sim sweep merge " + write("policy.json", unknown_policy).string());
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_TRUE(contains(p.err, "policy: must be")) << p.err;
  // Bad --shard values and --output without it.
  for (const char* shard : {"0/3", "4/3", "3", "a/b", "1/0", "1/3x"}) {
    const CommandResult b = run(sweep + "--shard " + shard);
    EXPECT_EQ(b.exit_code, 2) << shard;
    EXPECT_TRUE(contains(b.err, "--shard")) << b.err;
  }
  EXPECT_EQ(run(sweep + "--output " + other).exit_code, 2);
  for (const char* output : {"--json", "--format csv", "--plot x.svg"}) {
    const CommandResult b = run(sweep + "--shard 1/3 " + output);
    EXPECT_EQ(b.exit_code, 2) << output;
    EXPECT_TRUE(contains(b.err, "merge")) << b.err;
  }
  EXPECT_EQ(run("sim sweep --flights 2").exit_code, 2);  // no --world, no merge
}

// --- sim bench, worlds, help -----------------------------------------------------------------

TEST_F(SimCliTest, BenchPrintsTheRealtimeFactorLast) {
  const CommandResult r = run("sim bench --seconds 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_FALSE(out.empty());
  static const std::regex kLast(
      R"(sim realtime factor: n1=[0-9]+(\.[0-9]+)? n10=[0-9]+(\.[0-9]+)? n100=[0-9]+(\.[0-9]+)?)");
  EXPECT_TRUE(std::regex_match(out.back(), kLast)) << out.back();
  // A world without 100 spawns is refused.
  const CommandResult small = run("sim bench --seconds 1 --world wall");
  EXPECT_EQ(small.exit_code, 2);
  EXPECT_TRUE(contains(small.err, "100")) << small.err;
}

TEST_F(SimCliTest, WorldsListsTheBundledWorlds) {
  const CommandResult r = run("sim worlds");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), kBundledWorlds.size() + 1) << r.out;
  EXPECT_EQ(out.back().rfind("room:<seed>: ", 0), 0u) << out.back();
  for (std::size_t i = 0; i < kBundledWorlds.size(); ++i) {
    EXPECT_EQ(out[i].rfind(kBundledWorlds[i] + ": ", 0), 0u) << out[i];
    EXPECT_TRUE(contains(out[i], " spawns)")) << out[i];
  }
  EXPECT_TRUE(contains(r.out, "(1 obstacles, 0 people, 1 spawns)"));  // wall
}

TEST_F(SimCliTest, HelpMentionsTheCommandsAndOptions) {
  const CommandResult sim = run("sim --help");
  EXPECT_EQ(sim.exit_code, 0);
  for (const char* word : {"run", "sweep", "bench", "worlds"}) {
    EXPECT_TRUE(contains(sim.out, word)) << word;
  }
  const CommandResult r = run("sim run --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option :
       {"--world", "--vmax", "--seed", "--drones", "--duration", "--cruise-height", "--steering",
        "--plot", "--json", "--ideal-sensor"}) {
    EXPECT_TRUE(contains(r.out, option)) << option;
  }
  const CommandResult s = run("sim sweep --help");
  EXPECT_EQ(s.exit_code, 0);
  for (const char* option : {"--world", "--vmax", "--flights", "--jobs", "--format", "--plot"}) {
    EXPECT_TRUE(contains(s.out, option)) << option;
  }
  EXPECT_NE(run("sim").exit_code, 0);  // a subcommand is required
}

}  // namespace
