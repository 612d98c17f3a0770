// SPDX-License-Identifier: Apache-2.0
// The whole radio path flown as separate `tofpilot` processes: sim serve --crtp-udp (emulated
// Crazyflies) -> CRTP over UDP -> tofpilot bridge -> DDS -> tofpilot avoid -> DDS -> bridge ->
// CRTP -> sim, against the DDS-direct flight of the same world and seed; the bridge's deadman
// (hold, then land), an absent drone tolerated and reported, a simulator restart (unreachable,
// then reconnected with the log blocks rebuilt), and LinkStatus throughout. Runs inside
// tools/netns-run (loopback only).
#include <signal.h>

#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "testing/eventually.hpp"
#include "testing/process.hpp"

#include "tofpilot/dds/participant.hpp"
#include "tofpilot/ground/station.hpp"

namespace tofpilot {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::eventually;

const std::filesystem::path kTofpilot = TOFPILOT_EXE;

class CrtpFlight : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("tofpilot_crtp_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  std::string read(const std::string& name) {
    std::ifstream in(dir_ / name);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::unique_ptr<ChildProcess> start(const std::vector<std::string>& args,
                                      const std::string& log) {
    return std::make_unique<ChildProcess>(kTofpilot, args, dir_ / log);
  }
  static void stop(ChildProcess* p) {
    p->signal(SIGINT);
    ASSERT_TRUE(p->wait_for_exit(10s));
  }
  /// `sim serve` with --json prints one summary line per drone on stdout (into its log, after
  /// the stderr lines): the JSON objects by drone id.
  std::map<int, nlohmann::json> summaries(const std::string& log) {
    std::map<int, nlohmann::json> out;
    std::istringstream in(read(log));
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] != '{') continue;
      const auto j = nlohmann::json::parse(line);
      out[j.at("drone_id").get<int>()] = j;
    }
    return out;
  }

  std::filesystem::path dir_;
};

TEST_F(CrtpFlight, TheRadioPathFliesLikeDdsDirect) {
  // DDS-direct, paced: sim on DDS, avoid on DDS.
  {
    auto avoid = start({"avoid", "--steering", "off", "--flight-time", "12"}, "avoid1.log");
    auto sim = start({"sim", "serve", "--world", "wall", "--duration", "12", "--seed", "11",
                      "--realtime", "--end-when-landed", "--json"},
                     "direct.log");
    ASSERT_TRUE(sim->wait_for_exit(60s));
    EXPECT_EQ(sim->exit_code(), 0) << read("direct.log");
    stop(avoid.get());
  }
  // The radio path: emulated Crazyflie on UDP, the bridge, avoid on the other vendor.
  const auto config = write("cf.yaml", "drones:\n  - {id: 1, uri: udp://127.0.0.1:19850}\n");
  dds::ParticipantConfig pc;
  pc.name = "crtp flight test";
  auto watcher = dds::Participant::create(pc);
  auto links = watcher->create_reader<idl::LinkStatus>();
  std::mutex mutex;
  std::optional<idl::LinkStatus> last_link;
  links->on_sample([&](const idl::LinkStatus& s) {
    std::lock_guard<std::mutex> lock(mutex);
    last_link = s;
  });
  {
    auto avoid = start({"avoid", "--steering", "off", "--flight-time", "12", "--dds", "cyclone"},
                       "avoid2.log");
    auto bridge =
        start({"bridge", "--config", config.string(), "--toc-cache", (dir_ / "toc").string()},
              "bridge.log");
    auto sim = start({"sim", "serve", "--world", "wall", "--duration", "12", "--seed", "11",
                      "--crtp-udp", "19850", "--end-when-landed", "--json"},
                     "crtp.log");
    ASSERT_TRUE(sim->wait_for_exit(60s));
    EXPECT_EQ(sim->exit_code(), 0) << read("crtp.log");
    stop(bridge.get());
    stop(avoid.get());
  }
  const std::string bridge_log = read("bridge.log");
  EXPECT_NE(bridge_log.find("connected: protocol 12"), std::string::npos) << bridge_log;
  EXPECT_EQ(bridge_log.find("unreachable"), std::string::npos) << bridge_log;
  EXPECT_EQ(bridge_log.find("rebuilding"), std::string::npos) << bridge_log;

  const auto direct = summaries("direct.log");
  const auto crtp = summaries("crtp.log");
  ASSERT_EQ(direct.count(1), 1u) << read("direct.log");
  ASSERT_EQ(crtp.count(1), 1u) << read("crtp.log");
  const nlohmann::json& a = direct.at(1);
  const nlohmann::json& b = crtp.at(1);
  // Both paced on the wall clock: the same flight up to scheduling jitter. Stated tolerance:
  // distances within 0.10 m, stop distance and clearance within 0.05 m, flight time 0.5 s.
  EXPECT_EQ(a["crashed"], b["crashed"]);
  EXPECT_FALSE(b["crashed"].get<bool>());
  EXPECT_EQ(a["landing_reason"], b["landing_reason"]);
  EXPECT_NEAR(a["distance_m"].get<double>(), b["distance_m"].get<double>(), 0.10);
  EXPECT_NEAR(a["stop_distance_m"].get<double>(), b["stop_distance_m"].get<double>(), 0.05);
  EXPECT_NEAR(a["min_clearance_m"].get<double>(), b["min_clearance_m"].get<double>(), 0.05);
  EXPECT_NEAR(a["flight_time_s"].get<double>(), b["flight_time_s"].get<double>(), 0.5);
  EXPECT_NEAR(a["depth_frames"].get<double>(), b["depth_frames"].get<double>(), 5);
  std::cerr << "direct: " << a.dump() << "\ncrtp:   " << b.dump() << "\n";

  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_TRUE(last_link) << "no LinkStatus seen";
  EXPECT_EQ(last_link->drone_id, 1);
  EXPECT_EQ(last_link->link_kind, idl::LinkKind::kUdp);
  EXPECT_EQ(last_link->protocol_version, 12);
  EXPECT_GT(last_link->tof_frames, 200u);
  EXPECT_EQ(last_link->tof_frames_lost, 0u);
  EXPECT_EQ(last_link->bad_packets, 0u);
  EXPECT_EQ(last_link->unknown_log_blocks, 0u);
  EXPECT_EQ(last_link->unknown_packets, 0u);
  EXPECT_GT(last_link->latency_ms, 0.0f) << "timed link echoes";
  EXPECT_LT(last_link->latency_ms, 50.0f);
  links.reset();
  watcher.reset();
}

TEST_F(CrtpFlight, DeadmanHoldsThenLandsAndAnAbsentDroneIsReported) {
  // Drone 2's port has nobody: reported, retried, and drone 1 still flies.
  const auto config = write("cf.yaml",
                            "defaults: {hold_after_s: 0.3, land_after_s: 1.5}\n"
                            "drones:\n"
                            "  - {id: 1, uri: udp://127.0.0.1:19850}\n"
                            "  - {id: 2, uri: udp://127.0.0.1:19870}\n");
  auto bridge =
      start({"bridge", "--config", config.string(), "--toc-cache", (dir_ / "toc").string()},
            "bridge.log");
  auto sim = start({"sim", "serve", "--world", "wall", "--duration", "30", "--seed", "3",
                    "--crtp-udp", "19850", "--json"},
                   "sim.log");
  dds::ParticipantConfig pc;
  pc.name = "deadman test";
  auto p = dds::Participant::create(pc);
  auto commands = p->create_writer<idl::Command>();
  auto states = p->create_reader<idl::DroneState>();
  auto links = p->create_reader<idl::LinkStatus>();
  std::mutex mutex;
  std::map<int, idl::LinkStatus> link;
  std::optional<idl::DroneState> state;
  links->on_sample([&](const idl::LinkStatus& s) {
    std::lock_guard<std::mutex> lock(mutex);
    link[s.drone_id] = s;
  });
  states->on_sample([&](const idl::DroneState& s) {
    std::lock_guard<std::mutex> lock(mutex);
    if (s.drone_id == 1) state = s;
  });
  // The simulator takes drone 1 off itself; wait until it flies.
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return state && state->flight_mode == idl::FlightMode::kFlying;
      },
      20s))
      << read("bridge.log");
  // Fly it forward for 1 s, then go silent.
  for (int i = 0; i < 15; ++i) {
    idl::Command c{};
    c.drone_id = 1;
    c.mode = idl::CommandMode::kVelocity;
    c.source_id = 3;
    c.seq = static_cast<std::uint32_t>(i + 1);
    c.vx_mps = 0.3f;
    c.z_m = 0.6f;
    commands->write(c);
    std::this_thread::sleep_for(66ms);
  }
  ASSERT_TRUE(eventually(
      [&] { return read("bridge.log").find("holding position") != std::string::npos; }, 5s));
  ASSERT_TRUE(
      eventually([&] { return read("bridge.log").find("s: landing") != std::string::npos; }, 5s));
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return state && state->flight_mode == idl::FlightMode::kLanded;
      },
      10s))
      << "the deadman's land did not land it\n"
      << read("bridge.log") << read("sim.log");
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_EQ(link.count(2), 1u) << "the absent drone has a LinkStatus too";
    EXPECT_EQ(link[2].link_state, idl::LinkState::kConnecting);
    EXPECT_EQ(link[1].link_state, idl::LinkState::kConnected);
  }
  const std::string log = read("bridge.log");
  EXPECT_NE(log.find("drone 2 (udp://127.0.0.1:19870): no answer to the protocol version query"),
            std::string::npos)
      << log;
  stop(sim.get());
  const auto s = summaries("sim.log");
  ASSERT_EQ(s.count(1), 1u) << read("sim.log");
  EXPECT_EQ(s.at(1)["landing_reason"], "land_command");
  EXPECT_FALSE(s.at(1)["crashed"].get<bool>());

  // A new simulator on the same port (a reboot): unreachable, then back with new log blocks.
  sim = start({"sim", "serve", "--world", "wall", "--duration", "30", "--seed", "3", "--crtp-udp",
               "19850", "--no-takeoff"},
              "sim2.log");
  ASSERT_TRUE(eventually(
      [&] { return read("bridge.log").find("back: reconnected") != std::string::npos; }, 15s))
      << read("bridge.log");
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return link[1].reconnects >= 1 && link[1].link_state == idl::LinkState::kConnected;
      },
      5s));
  stop(sim.get());
  stop(bridge.get());
  links.reset();
  states.reset();
  commands.reset();
  p.reset();
}

// Regression (issue 14): the stop must latch on the radio path too. Through the bridge, the
// emulated Crazyflie locks itself as the firmware does (until a reboot): the ground's take-off is
// refused, and the ground's reset clears the bridge's latch but not the drone's, which still
// says stopped, so the reset is reported unconfirmed and the drone stays on the floor.
TEST_F(CrtpFlight, TheEmergencyStopLatchesOnTheRadioPath) {
  const auto config = write("cf.yaml", "drones:\n  - {id: 1, uri: udp://127.0.0.1:19850}\n");
  auto bridge =
      start({"bridge", "--config", config.string(), "--toc-cache", (dir_ / "toc").string()},
            "bridge.log");
  auto sim = start(
      {"sim", "serve", "--world", "wall", "--duration", "60", "--seed", "3", "--crtp-udp", "19850"},
      "sim.log");
  ground::StationConfig sc;
  sc.dds.name = "estop test ground";
  ground::GroundStation station(sc);
  const auto mode_of = [&]() -> std::optional<idl::FlightMode> {
    for (const auto& d : station.view().drones) {
      if (d.drone_id == 1 && d.state) return d.state->flight_mode;
    }
    return std::nullopt;
  };
  ASSERT_TRUE(eventually([&] { return mode_of() == idl::FlightMode::kFlying; }, 20s))
      << read("bridge.log") << read("sim.log");
  // The frame from the emulated decks: the wall world flies the flow deck alone.
  for (const auto& d : station.view().drones) {
    if (d.drone_id == 1) {
      EXPECT_EQ(d.state->position_frame, idl::PositionFrame::kOdometry);
    }
  }
  auto out = station.command({1}, idl::CommandMode::kEmergencyStop, 0.0f, 3s);
  ASSERT_EQ(out[0].result, ground::CommandResult::kConfirmed)
      << out[0].detail << read("bridge.log");
  EXPECT_EQ(out[0].flight_mode, idl::FlightMode::kStopped);
  out = station.command({1}, idl::CommandMode::kTakeOff, 0.5f, 2s);
  EXPECT_EQ(out[0].result, ground::CommandResult::kRefused) << out[0].detail;
  out = station.command({1}, idl::CommandMode::kResetEmergencyStop, 0.0f, 1s);
  EXPECT_EQ(out[0].result, ground::CommandResult::kTimedOut)
      << "the emulated Crazyflie should stay locked until a reboot: " << out[0].detail;
  out = station.command({1}, idl::CommandMode::kTakeOff, 0.5f, 2s);
  EXPECT_EQ(out[0].result, ground::CommandResult::kRefused) << out[0].detail;
  EXPECT_EQ(mode_of(), idl::FlightMode::kStopped);
  for (const auto& d : station.view().drones) {
    if (d.drone_id == 1 && d.truth) {
      EXPECT_LT(d.truth->position_m[2], 0.02f) << "it flies again";
    }
  }
  stop(sim.get());
  stop(bridge.get());
}

}  // namespace
}  // namespace tofpilot
