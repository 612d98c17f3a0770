// SPDX-License-Identifier: Apache-2.0
// The ground station against a peer that plays drones, an avoidance participant and the
// simulator clock: rates, link health as states stop, alerts, and commands confirmed by the
// drone's state with their latency. Every vendor pair; runs inside tools/netns-run.
#include "tofpilot/ground/station.hpp"

#include <atomic>
#include <thread>

#include <gtest/gtest.h>

#include "dds_testing/vendor_pairs.hpp"
#include "testing/eventually.hpp"

namespace tofpilot::ground {
namespace {

using namespace std::chrono_literals;
using dds::testing::VendorPair;
using idl::CommandMode;
using idl::FlightMode;
using tofpilot::testing::eventually;

const DroneView* find(const StationView& v, std::uint16_t id) {
  for (const auto& d : v.drones) {
    if (d.drone_id == id) return &d;
  }
  return nullptr;
}

bool has_alert(const std::vector<std::string>& alerts, const std::string& part) {
  for (const auto& a : alerts) {
    if (a.find(part) != std::string::npos) return true;
  }
  return false;
}

class GroundOverDds : public ::testing::TestWithParam<VendorPair> {
 protected:
  void SetUp() override {
    StationConfig sc;
    sc.dds.vendor = GetParam().reader;
    sc.dds.name = "ground under test";
    station_ = std::make_unique<GroundStation>(sc);
    dds::ParticipantConfig pc;
    pc.vendor = GetParam().writer;
    pc.name = "drones";
    peer_ = dds::Participant::create(pc);
    states_ = peer_->create_writer<idl::DroneState>();
    commands_out_ = peer_->create_writer<idl::Command>();
    decisions_ = peer_->create_writer<idl::AvoidanceDecision>();
    clock_ = peer_->create_writer<idl::SimClock>();
    commands_in_ = peer_->create_reader<idl::Command>();
    dds::ReaderOptions estop_options;
    estop_options.topic = "tofpilot/estop";
    estop_in_ = peer_->create_reader<idl::Command>(estop_options);
    // commands_out_: our own reader, and the station's on a participant of its own.
    ASSERT_TRUE(eventually([&] {
      return states_->status().matched >= 1 && commands_out_->status().matched >= 2 &&
             estop_in_->status().matched >= 1 && decisions_->status().matched >= 1 &&
             clock_->status().matched >= 1 && commands_in_->status().matched >= 1;
    })) << "no match";
  }
  void TearDown() override {
    stop_ = true;
    if (drone_thread_.joinable()) drone_thread_.join();
    estop_in_.reset();
    commands_in_.reset();
    clock_.reset();
    decisions_.reset();
    commands_out_.reset();
    states_.reset();
    peer_.reset();
    station_.reset();
  }

  idl::DroneState state(std::uint16_t id, FlightMode mode) {
    idl::DroneState s{};
    s.drone_id = id;
    s.flight_mode = mode;
    s.seq = ++seq_;
    s.battery_v = 4.0f;
    s.position_m = {1.0f, 2.0f, 0.5f};
    s.velocity_mps = {0.3f, 0.4f, 0.0f};
    return s;
  }

  /// Drones 1..n publishing states at 100 Hz and obeying land and emergency stop (the stop
  /// latches: they say stopped until a reset); `ignore_stop`: drone 1 flies on regardless.
  void fly_drones(int n, bool ignore_stop = false) {
    drone_thread_ = std::thread([this, n, ignore_stop] {
      std::vector<FlightMode> mode(static_cast<std::size_t>(n) + 1, FlightMode::kFlying);
      std::vector<idl::Command> in;
      while (!stop_) {
        in.clear();
        estop_in_->take(&in);  // the stop's path first, as a drone does
        commands_in_->take(&in);
        for (const auto& c : in) {
          if (c.drone_id < 1 || c.drone_id > n) continue;
          if (c.mode == CommandMode::kLand) mode[c.drone_id] = FlightMode::kLanding;
          if (c.mode == CommandMode::kEmergencyStop && !(ignore_stop && c.drone_id == 1)) {
            mode[c.drone_id] = FlightMode::kStopped;
          }
          if (c.mode == CommandMode::kEmergencyStop) ++stops_heard_;
          if (c.mode == CommandMode::kResetEmergencyStop &&
              mode[c.drone_id] == FlightMode::kStopped) {
            mode[c.drone_id] = FlightMode::kLanded;
          }
        }
        for (int id = 1; id <= n; ++id) {
          states_->write(state(static_cast<std::uint16_t>(id), mode[static_cast<std::size_t>(id)]));
        }
        std::this_thread::sleep_for(10ms);
      }
    });
  }

  std::unique_ptr<GroundStation> station_;
  std::unique_ptr<dds::Participant> peer_;
  std::unique_ptr<dds::Writer<idl::DroneState>> states_;
  std::unique_ptr<dds::Writer<idl::Command>> commands_out_;
  std::unique_ptr<dds::Writer<idl::AvoidanceDecision>> decisions_;
  std::unique_ptr<dds::Writer<idl::SimClock>> clock_;
  std::unique_ptr<dds::Reader<idl::Command>> commands_in_;
  std::unique_ptr<dds::Reader<idl::Command>> estop_in_;  ///< the stop's own path
  std::thread drone_thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> stops_heard_{0};
  std::uint32_t seq_ = 0;
};

TEST_P(GroundOverDds, ShowsEachDroneWithRatesAndLinkHealthThatDegradesWhenStatesStop) {
  for (int i = 0; i < 30; ++i) {
    states_->write(state(4, FlightMode::kFlying));
    idl::AvoidanceDecision d{};
    d.drone_id = 4;
    d.branch = idl::DecisionBranch::kCautionMove;
    d.target_bottom_row = 7;
    d.target_right_col = 7;
    decisions_->write(d);
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(eventually([&] {
    const auto v = station_->view();
    const DroneView* d = find(v, 4);
    return d && d->state && d->decision;
  }));
  StationView v = station_->view();
  const DroneView* d = find(v, 4);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->state->flight_mode, FlightMode::kFlying);
  EXPECT_EQ(d->decision->branch, idl::DecisionBranch::kCautionMove);
  EXPECT_EQ(d->health, LinkHealth::kOk);
  EXPECT_GE(d->state_traffic.count, 25u);
  EXPECT_GT(d->state_traffic.rate_hz, 5.0);  // about 30 in a 2 s window; bounded below only
  EXPECT_GE(d->state_traffic.age_s, 0.0);
  EXPECT_LT(d->depth.age_s, 0.0) << "never received";
  // States stop: stale, then lost, and said so.
  ASSERT_TRUE(eventually([&] { return find(station_->view(), 4)->health == LinkHealth::kStale; }));
  ASSERT_TRUE(eventually([&] { return find(station_->view(), 4)->health == LinkHealth::kLost; }));
  v = station_->view();
  EXPECT_TRUE(has_alert(find(v, 4)->alerts, "link lost")) << find(v, 4)->alerts.size();
}

TEST_P(GroundOverDds, TwoAvoidanceSendersForOneDroneAreReported) {
  // Both senders keep commanding until the station has heard them: samples written before the
  // station's reader matched the writer are gone (volatile), and across vendors discovery can
  // take longer than a burst of writes (this test once waited 10 s for a burst that was lost).
  std::uint32_t seq = 0;
  ASSERT_TRUE(eventually([&] {
    states_->write(state(2, FlightMode::kFlying));
    ++seq;
    for (const std::uint32_t sender : {0xAAAAu, 0xBBBBu}) {
      idl::Command c{};
      c.drone_id = 2;
      c.mode = CommandMode::kVelocity;
      c.source_id = 1;
      c.sender = sender;
      c.seq = seq;
      commands_out_->write(c);
    }
    std::this_thread::sleep_for(10ms);
    const auto v = station_->view();
    const DroneView* d = find(v, 2);
    return d && d->avoid_senders == 2;
  }));
  EXPECT_TRUE(has_alert(find(station_->view(), 2)->alerts, "2 avoidance participants"));
}

TEST_P(GroundOverDds, ASilentSimulatorClockIsReported) {
  idl::SimClock c{};
  c.pacing = idl::ClockPacing::kPaced;
  c.rate = 1.0f;
  c.sim_time_ns = 5'000'000'000;
  clock_->write(c);
  ASSERT_TRUE(eventually([&] { return station_->view().clock.has_value(); }));
  EXPECT_FALSE(has_alert(station_->view().alerts, "simulator gone"));
  ASSERT_TRUE(eventually([&] { return has_alert(station_->view().alerts, "simulator gone"); }));
  c.pacing = idl::ClockPacing::kFinished;
  clock_->write(c);
  ASSERT_TRUE(
      eventually([&] { return has_alert(station_->view().alerts, "simulation finished at 5.0"); }));
}

// Regression (issue 14): a swarm flying on positions that cannot be compared (flow-deck
// odometry) is an alert, per drone; in the shared world frame it is not.
TEST_P(GroundOverDds, ASwarmWithoutASharedPositionFrameIsAnAlert) {
  const auto publish = [&](idl::PositionFrame frame) {
    for (int k = 0; k < 5; ++k) {
      for (std::uint16_t id = 1; id <= 2; ++id) {
        idl::DroneState s = state(id, FlightMode::kFlying);
        s.position_frame = frame;
        states_->write(s);
      }
      std::this_thread::sleep_for(10ms);
    }
  };
  const auto blind = [&](std::uint16_t id) {
    const StationView v = station_->view();
    const DroneView* d = find(v, id);
    return d != nullptr && has_alert(d->alerts, "without a shared position frame");
  };
  publish(idl::PositionFrame::kOdometry);
  ASSERT_TRUE(eventually([&] { return blind(1) && blind(2); }, 5s));
  publish(idl::PositionFrame::kWorld);
  EXPECT_TRUE(eventually([&] { return !blind(1) && !blind(2); }, 5s));
}

TEST_P(GroundOverDds, EmergencyStopReachesEveryDroneAndIsConfirmedByItsState) {
  fly_drones(5);
  ASSERT_TRUE(station_->wait_for_drones({1, 2, 3, 4, 5}, 10s));
  ASSERT_TRUE(station_->wait_for_command_reader(10s));
  const auto outcomes = station_->command({1, 2, 3, 4, 5}, CommandMode::kEmergencyStop, 0.0f, 5s);
  ASSERT_EQ(outcomes.size(), 5u);
  for (const auto& o : outcomes) {
    EXPECT_EQ(o.result, CommandResult::kConfirmed) << "drone " << o.drone_id << ": " << o.detail;
    EXPECT_EQ(o.flight_mode, idl::FlightMode::kStopped);
    EXPECT_GT(o.latency_ms, 0.0);
  }
  // A second stop is sent again (a state can lie; a stop costs nothing) and confirmed by a
  // new state, never answered "already" from an old one.
  const int heard = stops_heard_;
  const auto again = station_->command({3}, CommandMode::kEmergencyStop, 0.0f, 1s);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].result, CommandResult::kConfirmed);
  EXPECT_EQ(again[0].flight_mode, idl::FlightMode::kStopped);
  EXPECT_TRUE(eventually([&] { return stops_heard_ > heard; }, 2s))
      << "the second stop was not sent";
  // Latched: a take-off is refused by the drone's state; the ground's reset clears it.
  auto up = station_->command({3}, CommandMode::kTakeOff, 0.5f, 1s);
  EXPECT_EQ(up[0].result, CommandResult::kRefused) << up[0].detail;
  EXPECT_FALSE(up[0].confirmed());
  auto reset = station_->command({3}, CommandMode::kResetEmergencyStop, 0.0f, 2s);
  EXPECT_EQ(reset[0].result, CommandResult::kConfirmed) << reset[0].detail;
  EXPECT_EQ(reset[0].flight_mode, idl::FlightMode::kLanded);
}

// Regression (issue 14): a spoofed `landed` state at 2 kHz made `ground estop` skip the drone
// ("already landed"), send nothing and report success while the drone flew on. Now the stop is
// always sent, and a confirmation needs every publisher of the drone's state to agree: a
// second publisher can delay it (reported), never fake it.
TEST_P(GroundOverDds, ASpoofedStateCannotSkipOrFakeTheEmergencyStop) {
  fly_drones(1, /*ignore_stop=*/true);  // drone 1 is really flying, and flies on
  dds::ParticipantConfig pc;
  pc.vendor = GetParam().writer;
  pc.name = "spoofer";
  auto spoofer = dds::Participant::create(pc);
  auto fake = spoofer->create_writer<idl::DroneState>();
  std::atomic<FlightMode> claim{FlightMode::kLanded};
  std::atomic<bool> spoofing{true};
  std::thread spoof([&] {
    std::uint32_t seq = 0;
    while (spoofing) {  // 2 kHz, until the test ends
      idl::DroneState s{};
      s.drone_id = 1;
      s.flight_mode = claim.load();
      s.seq = ++seq;
      s.battery_v = 4.0f;
      fake->write(s);
      std::this_thread::sleep_for(500us);
    }
  });
  ASSERT_TRUE(station_->wait_for_drones({1}, 10s));
  ASSERT_TRUE(station_->wait_for_command_reader(10s));
  ASSERT_TRUE(eventually(
      [&] {
        const StationView v = station_->view();
        const DroneView* d = find(v, 1);
        return d != nullptr && d->state_publishers == 2;
      },
      5s))
      << "two publishers of drone 1's state not seen";
  EXPECT_TRUE(has_alert(find(station_->view(), 1)->alerts, "publishers of its state"));

  const int heard = stops_heard_;
  auto out = station_->command({1}, CommandMode::kEmergencyStop, 0.0f, 700ms);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].result, CommandResult::kTimedOut) << out[0].detail;
  EXPECT_GT(stops_heard_.load(), heard) << "the stop was not sent";
  EXPECT_NE(out[0].detail.find("disagree"), std::string::npos) << out[0].detail;

  // A spoofer that claims the stop worked cannot confirm it either: the drone says flying.
  claim = FlightMode::kStopped;
  out = station_->command({1}, CommandMode::kEmergencyStop, 0.0f, 700ms);
  EXPECT_EQ(out[0].result, CommandResult::kTimedOut) << out[0].detail;
  EXPECT_FALSE(out[0].confirmed());
  spoofing = false;
  spoof.join();
  fake.reset();
  spoofer.reset();
}

TEST_P(GroundOverDds, ACommandNobodyObeysIsReportedUnconfirmed) {
  fly_drones(1);
  ASSERT_TRUE(station_->wait_for_drones({1}, 10s));
  // Drone 1 never takes off again in this peer: a take-off of a flying drone is "already".
  auto out = station_->command({1}, CommandMode::kTakeOff, 0.5f, 1s);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].result, CommandResult::kAlready);
  EXPECT_EQ(out[0].flight_mode, idl::FlightMode::kFlying);
  EXPECT_EQ(out[0].detail, "already flying");
  // Drone 9 does not exist: no state shows anything.
  out = station_->command({9}, CommandMode::kLand, 0.0f, 300ms);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].result, CommandResult::kTimedOut);
  EXPECT_FALSE(out[0].confirmed());
  EXPECT_EQ(out[0].flight_mode, std::nullopt);
  EXPECT_NE(out[0].detail.find("no state"), std::string::npos) << out[0].detail;
}

INSTANTIATE_TEST_SUITE_P(AllVendorPairs, GroundOverDds, dds::testing::all_vendor_pairs(),
                         dds::testing::vendor_pair_name);

}  // namespace
}  // namespace tofpilot::ground
