// SPDX-License-Identifier: Apache-2.0
// The bridge's Crazyflie client against the simulator's emulated Crazyflie, joined by an
// in-memory link on a manual drone clock: the connect sequence, the TOC cache, telemetry (pitch
// sign, FP16 attitude), parameters, log blocks lost to the link watchdog and rebuilt, hover types
// by protocol version, the high-level commander's priority rule, emergency stops, ToF frames,
// and bad input counted.
#include <deque>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tofpilot/bridge/crazyflie_client.hpp"
#include "tofpilot/emulator/emulated_crazyflie.hpp"

namespace tofpilot {
namespace {

using namespace std::chrono_literals;
using bridge::CrazyflieClient;
using emulator::EmulatedCrazyflie;
using protocol::CrtpPacket;

/// A Link straight into an EmulatedCrazyflie. The drone's clock moves only when the test says.
class PairLink final : public bridge::Link {
 public:
  explicit PairLink(EmulatedCrazyflie* drone) : drone_(drone) {}
  void send(const protocol::CrtpPacket& p) override {
    if (cut) return;
    ++counters_.packets_sent;
    drone_->on_packet(p, now_ns, &commands);
    drain();
  }
  std::optional<protocol::CrtpPacket> receive(std::chrono::milliseconds) override {
    drone_->tick(now_ns);
    drain();
    if (rx_.empty()) return std::nullopt;
    protocol::CrtpPacket p = rx_.front();
    rx_.pop_front();
    ++counters_.packets_received;
    heard_ = Clock::now();
    return p;
  }
  [[nodiscard]] bridge::LinkCounters counters() const override { return counters_; }
  [[nodiscard]] const bridge::LinkUri& uri() const override { return uri_; }
  [[nodiscard]] std::optional<Clock::time_point> last_heard() const override { return heard_; }
  void inject(const protocol::CrtpPacket& p) { rx_.push_back(p); }

  std::uint64_t now_ns = 1'000'000'000;
  bool cut = false;  ///< out of range: nothing gets through
  std::vector<idl::Command> commands;

 private:
  void drain() {
    auto& out = drone_->outbox();
    if (!cut) rx_.insert(rx_.end(), out.begin(), out.end());
    out.clear();
  }
  EmulatedCrazyflie* drone_;
  std::deque<protocol::CrtpPacket> rx_;
  bridge::LinkCounters counters_;
  bridge::LinkUri uri_;
  std::optional<Clock::time_point> heard_;
};

class Emulation : public ::testing::Test {
 protected:
  void SetUp() override {
    cache_dir_ =
        std::filesystem::temp_directory_path() /
        ("tofpilot_toc_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(cache_dir_);
  }
  void TearDown() override { std::filesystem::remove_all(cache_dir_); }

  void make(emulator::EmulatedCrazyflieConfig config = {}) {
    drone_ = std::make_unique<EmulatedCrazyflie>(3, config);
    link_ = std::make_unique<PairLink>(drone_.get());
    cache_ = std::make_unique<bridge::TocCache>(cache_dir_);
    CrazyflieClient::Options o;
    o.cache = cache_.get();
    o.request_timeout = 5ms;
    o.request_tries = 2;
    client_ = std::make_unique<CrazyflieClient>(*link_, o);
  }
  idl::DroneState state() {
    idl::DroneState s{};
    s.drone_id = 3;
    s.flight_mode = idl::FlightMode::kFlying;
    s.position_m = {1.5f, -2.25f, 0.5f};
    s.velocity_mps = {0.3f, 0.1f, 0.0f};
    s.roll_deg = 2.0f;
    s.pitch_deg = 5.0f;  // nose down
    s.yaw_deg = -30.0f;
    s.battery_v = 3.9f;
    return s;
  }
  /// Advances the drone's clock in steps, polling the client, and returns the last telemetry.
  std::optional<bridge::CrazyflieTelemetry> run_for(std::uint64_t ns) {
    std::optional<bridge::CrazyflieTelemetry> last;
    for (std::uint64_t t = 0; t < ns; t += 10'000'000) {
      link_->now_ns += 10'000'000;
      client_->poll(0ms);
      if (auto tel = client_->take_telemetry()) last = tel;
    }
    return last;
  }

  std::filesystem::path cache_dir_;
  std::unique_ptr<EmulatedCrazyflie> drone_;
  std::unique_ptr<PairLink> link_;
  std::unique_ptr<bridge::TocCache> cache_;
  std::unique_ptr<CrazyflieClient> client_;
};

TEST_F(Emulation, ConnectsDownloadsTheTocsOnceThenUsesTheCache) {
  make();
  ASSERT_TRUE(client_->connect()) << client_->error();
  EXPECT_EQ(client_->protocol().version, 12);
  EXPECT_EQ(client_->log_toc().items, drone_->log_toc().items);
  EXPECT_EQ(client_->param_toc().items, drone_->param_toc().items);
  EXPECT_EQ(client_->counters().toc_downloads, 2u);
  EXPECT_EQ(drone_->active_log_blocks(), 2u);
  EXPECT_TRUE(std::filesystem::exists(cache_->file(5, drone_->log_toc().crc)));

  // A second connection (same firmware) asks only for the TOC info, not the items.
  const std::uint64_t before = drone_->counters().packets_in;
  ASSERT_TRUE(client_->connect()) << client_->error();
  EXPECT_EQ(client_->counters().toc_cache_hits, 2u);
  EXPECT_LT(drone_->counters().packets_in - before, 12u);
  EXPECT_EQ(client_->log_toc().items, drone_->log_toc().items);
}

TEST_F(Emulation, ACorruptCacheEntryIsCountedAndDownloadedAgain) {
  make();
  ASSERT_TRUE(client_->connect());
  const auto path = cache_->file(5, drone_->log_toc().crc);
  {
    std::ofstream f(path);
    f << R"({"port":5,"crc":1,"items":[]})";  // another CRC inside
  }
  ASSERT_TRUE(client_->connect()) << client_->error();
  EXPECT_EQ(client_->counters().toc_crc_mismatches, 1u);
  EXPECT_EQ(client_->counters().toc_downloads, 3u);
  EXPECT_EQ(client_->log_toc().items, drone_->log_toc().items);
}

TEST_F(Emulation, TelemetryCarriesTheStateWithThePitchSignFixed) {
  make();
  ASSERT_TRUE(client_->connect());
  drone_->on_state(state());
  const auto t = run_for(100'000'000);
  ASSERT_TRUE(t);
  EXPECT_FLOAT_EQ(t->position_m[0], 1.5f);
  EXPECT_FLOAT_EQ(t->position_m[1], -2.25f);
  EXPECT_FLOAT_EQ(t->velocity_mps[0], 0.3f);
  EXPECT_NEAR(t->roll_deg, 2.0f, 0.01f);   // FP16 on the wire
  EXPECT_NEAR(t->pitch_deg, 5.0f, 0.01f);  // inverted by the firmware, back here
  EXPECT_NEAR(t->yaw_deg, -30.0f, 0.05f);
  EXPECT_FLOAT_EQ(t->battery_v, 3.9f);
  ASSERT_TRUE(t->flight_mode);
  EXPECT_EQ(*t->flight_mode, static_cast<std::uint8_t>(idl::FlightMode::kFlying));
  EXPECT_NE(t->supervisor_info & (1u << 4), 0u) << "flying bit";
  EXPECT_GE(client_->counters().telemetry, 4u);  // 50 Hz over 0.1 s
  ASSERT_TRUE(client_->clock().offset_ns());
}

TEST_F(Emulation, ParametersByName) {
  make();
  ASSERT_TRUE(client_->connect());
  EXPECT_EQ(client_->get_param("tofpilot.streamTof"), 1.0);
  EXPECT_TRUE(client_->set_param("tofpilot.streamTof", 0.0)) << client_->error();
  EXPECT_EQ(drone_->param("tofpilot.streamTof"), 0.0);
  EXPECT_EQ(client_->get_param("tofpilot.streamTof"), 0.0);
  EXPECT_TRUE(client_->set_param("pm.lowVoltage", 3.4)) << client_->error();
  EXPECT_NEAR(*drone_->param("pm.lowVoltage"), 3.4, 1e-6);
  EXPECT_FALSE(client_->set_param("firmware.revision0", 1.0));
  EXPECT_NE(client_->error().find("read-only"), std::string::npos) << client_->error();
  EXPECT_FALSE(client_->get_param("no.such"));
  EXPECT_NE(client_->error().find("unknown parameter 'no.such'"), std::string::npos);
}

TEST_F(Emulation, TheLinkWatchdogDeletesTheBlocksAndAReconnectRebuildsThem) {
  make();
  ASSERT_TRUE(client_->connect());
  drone_->on_state(state());
  ASSERT_TRUE(run_for(50'000'000));
  link_->cut = true;  // out of range for 1.5 s
  run_for(1'500'000'000);
  link_->cut = false;
  EXPECT_EQ(drone_->active_log_blocks(), 0u);
  EXPECT_EQ(drone_->counters().link_timeouts, 1u);
  EXPECT_FALSE(run_for(200'000'000)) << "telemetry without log blocks";
  ASSERT_TRUE(client_->connect()) << client_->error();
  EXPECT_EQ(drone_->active_log_blocks(), 2u);
  EXPECT_TRUE(run_for(100'000'000));
}

TEST_F(Emulation, AnAbsentDroneIsAClearConnectError) {
  make();
  link_->cut = true;
  EXPECT_FALSE(client_->connect());
  EXPECT_NE(client_->error().find("no answer to the protocol version query"), std::string::npos)
      << client_->error();
}

TEST_F(Emulation, HoverTypeFollowsTheProtocolAndTheYawSignSurvivesBoth) {
  for (std::uint8_t version : {std::uint8_t{8}, std::uint8_t{12}}) {
    emulator::EmulatedCrazyflieConfig c;
    c.protocol_version = version;
    make(c);
    ASSERT_TRUE(client_->connect()) << client_->error();
    EXPECT_EQ(client_->protocol().modern_hover(), version >= 9);
    link_->commands.clear();
    client_->hover(0.2f, -0.1f, 30.0f, 0.5f);  // counter-clockwise
    ASSERT_EQ(link_->commands.size(), 1u);
    const idl::Command& cmd = link_->commands[0];
    EXPECT_EQ(cmd.mode, idl::CommandMode::kVelocity);
    EXPECT_FLOAT_EQ(cmd.vx_mps, 0.2f);
    EXPECT_FLOAT_EQ(cmd.vy_mps, -0.1f);
    EXPECT_FLOAT_EQ(cmd.yaw_rate_dps, 30.0f) << "protocol " << int{version};
    EXPECT_FLOAT_EQ(cmd.z_m, 0.5f);
  }
}

TEST_F(Emulation, HighLevelLandNeedsNotifySetpointStopAfterStreaming) {
  make();
  ASSERT_TRUE(client_->connect());
  drone_->on_state(state());
  client_->hover(0.0f, 0.0f, 0.0f, 0.5f);
  link_->commands.clear();
  client_->land(0.0f, 2.0f);
  EXPECT_TRUE(link_->commands.empty()) << "refused while setpoints hold the commander";
  EXPECT_EQ(drone_->counters().hl_rejected, 1u);
  client_->poll(std::chrono::milliseconds(0));
  EXPECT_EQ(client_->counters().hl_refused, 1u) << "the EBUSY reply is read, not unknown";
  client_->notify_setpoint_stop();
  client_->land(0.0f, 2.0f);
  ASSERT_EQ(link_->commands.size(), 1u);
  EXPECT_EQ(link_->commands[0].mode, idl::CommandMode::kLand);
  client_->poll(std::chrono::milliseconds(0));
  EXPECT_EQ(client_->counters().hl_refused, 1u);
  EXPECT_EQ(client_->counters().unknown_packets, 0u);
}

TEST_F(Emulation, EmergencyStopOnTheSupervisorPortOrTheOldLocalizationPort) {
  for (std::uint8_t version : {std::uint8_t{11}, std::uint8_t{12}}) {
    emulator::EmulatedCrazyflieConfig c;
    c.protocol_version = version;
    make(c);
    ASSERT_TRUE(client_->connect());
    drone_->on_state(state());
    link_->commands.clear();
    client_->emergency_stop();
    ASSERT_EQ(link_->commands.size(), 1u) << "protocol " << int{version};
    EXPECT_EQ(link_->commands[0].mode, idl::CommandMode::kEmergencyStop);
    client_->hover(0.5f, 0.0f, 0.0f, 0.5f);
    EXPECT_EQ(link_->commands.size(), 1u) << "locked until reboot";
  }
}

TEST_F(Emulation, ToFFramesArriveWholeOverTheAppChannel) {
  make();
  ASSERT_TRUE(client_->connect());
  idl::DepthFrame f{};
  f.drone_id = 3;
  f.resolution = 8;
  f.drone_stamp_ns = 1'234'000'000;
  for (int i = 0; i < 64; ++i) {
    f.distance_mm[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(100 + 7 * i);
    f.status[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i % 2 ? 5 : 255);
    f.nb_target[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i % 3 ? 1 : 0);
  }
  drone_->on_depth(f);
  drone_->on_depth(f);
  client_->poll(0ms);
  const auto frames = client_->take_frames();
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].drone_ms, 1234u);
  EXPECT_EQ(frames[0].distance_mm, f.distance_mm);
  EXPECT_EQ(frames[0].status, f.status);
  EXPECT_EQ(frames[0].nb_target, f.nb_target);
  // streamTof = 0 stops them.
  ASSERT_TRUE(client_->set_param("tofpilot.streamTof", 0));
  drone_->on_depth(f);
  client_->poll(0ms);
  EXPECT_TRUE(client_->take_frames().empty());
}

TEST_F(Emulation, BadInputIsCountedAndDropped) {
  make();
  ASSERT_TRUE(client_->connect());
  drone_->on_state(state());
  // Log data for a block nobody created, a short one for ours, an unknown port.
  link_->inject(*protocol::make_packet(protocol::CrtpPort::kLog, 2,
                                       std::array<std::uint8_t, 8>{9, 1, 0, 0, 1, 2, 3, 4}));
  link_->inject(*protocol::make_packet(protocol::CrtpPort::kLog, 2,
                                       std::array<std::uint8_t, 6>{1, 1, 0, 0, 1, 2}));
  protocol::CrtpPacket odd;
  odd.port = 11;
  odd.size = 1;
  link_->inject(odd);
  client_->poll(0ms);
  EXPECT_EQ(client_->counters().unknown_log_blocks, 1u);
  EXPECT_EQ(client_->counters().bad_log_data, 1u);
  EXPECT_EQ(client_->counters().unknown_packets, 1u);
  // The drone's own (good) telemetry still comes through, untouched by the short block.
  const auto t = run_for(50'000'000);
  ASSERT_TRUE(t);
  EXPECT_FLOAT_EQ(t->position_m[0], 1.5f);
  // Also on the drone side: an unknown port is counted there.
  link_->send(odd);
  EXPECT_EQ(drone_->counters().unknown, 1u);
}

}  // namespace
}  // namespace tofpilot
