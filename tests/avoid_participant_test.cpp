// SPDX-License-Identifier: Apache-2.0
// `tofpilot avoid` over DDS, against a peer that plays the drones and the ground: answers per
// frame as the in-process service would, obeys the ground, filters drones; every vendor pair.
// Runs inside tools/netns-run (loopback only).
#include "tofpilot/avoid/avoid_participant.hpp"

#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "dds_testing/vendor_pairs.hpp"
#include "testing/eventually.hpp"

namespace tofpilot::avoid {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using dds::testing::VendorPair;
using idl::CommandMode;
using idl::FlightMode;

constexpr std::uint64_t kFramePeriodNs = 66'666'667;

using tofpilot::testing::eventually;

idl::DroneState flying(std::uint16_t id, std::uint64_t t) {
  idl::DroneState s{};
  s.drone_id = id;
  s.flight_mode = FlightMode::kFlying;
  s.stamp_ns = t;
  s.battery_v = 4.0f;
  s.position_m = {0.0f, 0.0f, 0.6f};
  return s;
}

idl::DepthFrame wall(std::uint16_t id, std::uint64_t t, std::uint32_t seq, std::int16_t mm) {
  idl::DepthFrame f{};
  f.drone_id = id;
  f.resolution = 8;
  f.seq = seq;
  f.drone_stamp_ns = t;
  f.status.fill(255);
  for (int z = 16; z < 48; ++z) {
    const auto i = static_cast<std::size_t>(z);
    f.distance_mm[i] = mm;
    f.nb_target[i] = 1;
    f.status[i] = 5;
  }
  return f;
}

class AvoidOverDds : public ::testing::TestWithParam<VendorPair> {
 protected:
  // The peer (drones + ground) uses the pair's writer vendor, avoid the reader vendor.
  void start(std::set<std::uint16_t> drones = {}) {
    AvoidParticipantOptions o;
    o.dds.vendor = GetParam().reader;
    o.dds.name = "avoid under test";
    o.service.ack_every_frame = true;
    o.drones = std::move(drones);
    avoid_ = std::make_unique<AvoidParticipant>(o, nullptr);
    dds::ParticipantConfig pc;
    pc.vendor = GetParam().writer;
    pc.name = "drones and ground";
    peer_ = dds::Participant::create(pc);
    states_ = peer_->create_writer<idl::DroneState>();
    frames_ = peer_->create_writer<idl::DepthFrame>();
    ground_ = peer_->create_writer<idl::Command>();
    commands_ = peer_->create_reader<idl::Command>();
    decisions_ = peer_->create_reader<idl::AvoidanceDecision>();
    spinner_ = std::thread([this] { avoid_->run(stop_); });
    // The ground's writer: our own command reader, and avoid's, which has a participant of
    // its own (discovered apart from the one that reads the frames).
    ASSERT_TRUE(eventually([&] {
      return states_->status().matched >= 1 && frames_->status().matched >= 1 &&
             ground_->status().matched >= 2 && commands_->status().matched >= 1 &&
             decisions_->status().matched >= 1;
    })) << "no match";
  }
  void TearDown() override {
    stop_ = true;
    if (spinner_.joinable()) spinner_.join();
    commands_.reset();
    decisions_.reset();
    ground_.reset();
    frames_.reset();
    states_.reset();
    peer_.reset();
    avoid_.reset();
  }
  /// The avoid's answer to one frame (its stamp), skipping commands it echoed for the ground.
  std::optional<idl::Command> answer(std::uint16_t drone, std::uint64_t stamp_ns) {
    std::optional<idl::Command> found;
    eventually(
        [&] {
          std::vector<idl::Command> in;
          commands_->take(&in);
          for (const auto& c : in) {
            if (c.source_id == 1 && c.drone_id == drone && c.stamp_ns == stamp_ns) found = c;
          }
          return found.has_value();
        },
        5000ms);
    return found;
  }

  std::unique_ptr<AvoidParticipant> avoid_;
  std::unique_ptr<dds::Participant> peer_;
  std::unique_ptr<dds::Writer<idl::DroneState>> states_;
  std::unique_ptr<dds::Writer<idl::DepthFrame>> frames_;
  std::unique_ptr<dds::Writer<idl::Command>> ground_;
  std::unique_ptr<dds::Reader<idl::Command>> commands_;
  std::unique_ptr<dds::Reader<idl::AvoidanceDecision>> decisions_;
  std::atomic<bool> stop_{false};
  std::thread spinner_;
};

TEST_P(AvoidOverDds, AnswersEveryFrameAsTheServiceWouldAndObeysTheGround) {
  start();
  AvoidServiceConfig reference_config;
  reference_config.ack_every_frame = true;
  AvoidService reference(reference_config);
  AvoidOutput ref;
  reference.on_state(flying(3, 0), &ref);
  ASSERT_TRUE(states_->write(flying(3, 0)));
  // Let the state land before the frames (they travel on different topics).
  ASSERT_TRUE(eventually([&] { return avoid_->service().stats(3) != nullptr; }));
  for (std::uint32_t k = 1; k <= 10; ++k) {
    const std::uint64_t t = k * kFramePeriodNs;
    const idl::DepthFrame f = wall(3, t, k, static_cast<std::int16_t>(1500 - 80 * k));
    ASSERT_TRUE(frames_->write(f));
    const auto got = answer(3, t);
    ASSERT_TRUE(got.has_value()) << "no answer to frame " << k;
    ref.clear();
    reference.on_depth(f, &ref);
    ASSERT_EQ(ref.commands.size(), 1u);
    EXPECT_EQ(got->mode, CommandMode::kVelocity);
    EXPECT_EQ(got->vx_mps, ref.commands[0].vx_mps) << "frame " << k;
    EXPECT_EQ(got->yaw_rate_dps, ref.commands[0].yaw_rate_dps) << "frame " << k;
    EXPECT_EQ(got->z_m, ref.commands[0].z_m) << "frame " << k;
  }
  // Decisions keep the latest sample per drone (the topic's QoS): the last is frame 10's.
  std::vector<idl::AvoidanceDecision> decisions;
  ASSERT_TRUE(eventually([&] {
    decisions_->take(&decisions);
    return !decisions.empty() && decisions.back().frame_seq == 10u;
  }));
  EXPECT_EQ(decisions.back().drone_id, 3);
  EXPECT_EQ(decisions.back().stamp_ns, 10 * kFramePeriodNs);
  // The ground lands the drone: from then on the frames are only acknowledged (idle).
  idl::Command land{};
  land.drone_id = 3;
  land.mode = CommandMode::kLand;
  land.source_id = 0;
  ASSERT_TRUE(ground_->write(land));
  // Frames keep coming; once the land has arrived they are only acknowledged (idle).
  std::uint64_t t = 100 * kFramePeriodNs;
  ASSERT_TRUE(eventually([&] {
    t += kFramePeriodNs;
    if (!frames_->write(wall(3, t, 99, 900))) return false;
    const auto got = answer(3, t);
    return got && got->mode == CommandMode::kIdle;
  })) << "the ground's land was not obeyed";
}

TEST_P(AvoidOverDds, OnlyTheSelectedDronesAreFlown) {
  start({5});
  ASSERT_TRUE(states_->write(flying(5, 0)));
  ASSERT_TRUE(states_->write(flying(6, 0)));
  ASSERT_TRUE(eventually([&] { return avoid_->service().stats(5) != nullptr; }));
  ASSERT_TRUE(frames_->write(wall(6, kFramePeriodNs, 1, 1200)));
  ASSERT_TRUE(frames_->write(wall(5, kFramePeriodNs, 1, 1200)));
  ASSERT_TRUE(answer(5, kFramePeriodNs).has_value());
  EXPECT_EQ(avoid_->service().stats(6), nullptr) << "drone 6 is not ours";
}

INSTANTIATE_TEST_SUITE_P(VendorPairs, AvoidOverDds, dds::testing::all_vendor_pairs(),
                         dds::testing::vendor_pair_name);

}  // namespace
}  // namespace tofpilot::avoid
