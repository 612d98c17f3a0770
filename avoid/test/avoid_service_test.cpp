// SPDX-License-Identifier: Apache-2.0
// The multi-drone avoidance service: decisions as the core makes them, per-drone state,
// frame timeouts, the ground's take-off / land / stop, the supervisor's landing.
#include "tofpilot/avoid/avoid_service.hpp"

#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "tofpilot/onboard/avoidance_core.hpp"

namespace tofpilot::avoid {
namespace {

using idl::CommandMode;
using idl::FlightMode;

constexpr std::uint64_t kFramePeriodNs = 66'666'667;
constexpr std::uint64_t kStatePeriodNs = 10'000'000;

idl::DroneState state(std::uint16_t id, FlightMode mode, std::uint64_t stamp_ns,
                      float battery_v = 4.0f) {
  idl::DroneState s{};
  s.drone_id = id;
  s.flight_mode = mode;
  s.stamp_ns = stamp_ns;
  s.battery_v = battery_v;
  s.position_m = {0.0f, 0.0f, 0.6f};
  return s;
}

/// A wall `distance_mm` ahead over the middle of the view, columns [col0, col1).
idl::DepthFrame frame(std::uint16_t id, std::uint64_t stamp_ns, std::int16_t distance_mm,
                      int col0 = 2, int col1 = 6, std::uint32_t seq = 0) {
  idl::DepthFrame f{};
  f.drone_id = id;
  f.resolution = 8;
  f.seq = seq;
  f.drone_stamp_ns = stamp_ns;
  f.status.fill(255);
  for (int row = 2; row < 6; ++row) {
    for (int col = col0; col < col1; ++col) {
      const auto i = static_cast<std::size_t>(row * 8 + col);
      f.distance_mm[i] = distance_mm;
      f.nb_target[i] = 1;
      f.status[i] = 5;
    }
  }
  return f;
}

idl::Command ground(std::uint16_t id, CommandMode mode) {
  idl::Command c{};
  c.drone_id = id;
  c.mode = mode;
  c.source_id = 0;
  return c;
}

TEST(AvoidService, DecidesExactlyAsTheCoreAndPublishesTheDecision) {
  AvoidService service({});
  onboard::AvoidanceCore core;  // the reference, fed the same frames
  AvoidOutput out;
  service.on_state(state(7, FlightMode::kFlying, 0), &out);
  ASSERT_TRUE(out.commands.empty());  // no auto take-off by default
  for (int k = 1; k <= 40; ++k) {
    const std::uint64_t t = static_cast<std::uint64_t>(k) * kFramePeriodNs;
    const idl::DepthFrame f = frame(7, t, static_cast<std::int16_t>(1800 - 30 * k), k % 3, 6,
                                    static_cast<std::uint32_t>(k));
    out.clear();
    service.on_depth(f, &out);
    onboard::FrameDecision want;
    core.step(to_core_frame(f), &want);
    ASSERT_EQ(out.commands.size(), 1u);
    ASSERT_EQ(out.decisions.size(), 1u);
    const idl::Command& c = out.commands[0];
    EXPECT_EQ(c.mode, CommandMode::kVelocity);
    EXPECT_EQ(c.drone_id, 7);
    EXPECT_EQ(c.source_id, 1);
    EXPECT_EQ(c.stamp_ns, t);  // the drone's clock: lockstep transports match on it
    EXPECT_EQ(c.vx_mps, want.setpoint.vx_mps);
    EXPECT_EQ(c.yaw_rate_dps, want.setpoint.yaw_rate_dps);
    EXPECT_EQ(c.z_m, want.setpoint.z_m);
    const idl::AvoidanceDecision& d = out.decisions[0];
    EXPECT_EQ(d.frame_seq, static_cast<std::uint32_t>(k));
    EXPECT_EQ(static_cast<int>(d.branch), static_cast<int>(want.command.branch));
    EXPECT_EQ(d.has_target, want.features.has_target);
    EXPECT_EQ(d.cmd_turn_out, want.command.turn_out);
    EXPECT_EQ(d.sp_vx_mps, c.vx_mps);
    if (want.features.has_target) {
      EXPECT_EQ(d.target_min_distance_mm, want.features.target.min_distance_mm);
    }
  }
  EXPECT_EQ(service.stats(7)->frames, 40u);
}

TEST(AvoidService, DronesKeepTheirOwnState) {
  // Interleaving two drones gives each the outputs it would get alone.
  AvoidService both({}), alone_a({}), alone_b({});
  AvoidOutput o_both, o_a, o_b;
  for (AvoidService* s : {&both, &alone_a}) s->on_state(state(1, FlightMode::kFlying, 0), &o_a);
  for (AvoidService* s : {&both, &alone_b}) s->on_state(state(2, FlightMode::kFlying, 0), &o_b);
  for (int k = 1; k <= 30; ++k) {
    const std::uint64_t t = static_cast<std::uint64_t>(k) * kFramePeriodNs;
    const idl::DepthFrame fa = frame(1, t, 900, 0, 3);  // left: turns right, hard
    const idl::DepthFrame fb = frame(2, t, static_cast<std::int16_t>(1500 - 20 * k), 4, 8);
    o_both.clear();
    o_a.clear();
    o_b.clear();
    both.on_depth(fa, &o_both);
    both.on_depth(fb, &o_both);
    alone_a.on_depth(fa, &o_a);
    alone_b.on_depth(fb, &o_b);
    ASSERT_EQ(o_both.commands.size(), 2u);
    EXPECT_EQ(o_both.commands[0].yaw_rate_dps, o_a.commands[0].yaw_rate_dps) << "frame " << k;
    EXPECT_EQ(o_both.commands[0].vx_mps, o_a.commands[0].vx_mps) << "frame " << k;
    EXPECT_EQ(o_both.commands[1].yaw_rate_dps, o_b.commands[0].yaw_rate_dps) << "frame " << k;
    EXPECT_EQ(o_both.commands[1].vx_mps, o_b.commands[0].vx_mps) << "frame " << k;
  }
}

TEST(AvoidService, MissingFramesStopAndHoldOnceWarnedThenFlyOnWhenTheyReturn) {
  AvoidServiceConfig config;
  AvoidService service(config);
  AvoidOutput out;
  service.on_state(state(3, FlightMode::kFlying, 0), &out);
  service.on_depth(frame(3, kFramePeriodNs, 1900), &out);
  ASSERT_EQ(out.commands.size(), 1u);
  // States keep coming, frames do not: within 3 periods nothing happens.
  const std::uint64_t last_frame = kFramePeriodNs;
  const std::uint64_t timeout = 3 * kFramePeriodNs;
  int holds = 0, warnings = 0;
  for (std::uint64_t t = last_frame + kStatePeriodNs;
       t < last_frame + timeout + 30 * kStatePeriodNs; t += kStatePeriodNs) {
    out.clear();
    service.on_state(state(3, FlightMode::kFlying, t), &out);
    warnings += static_cast<int>(out.warnings.size());
    if (t - last_frame <= timeout) {
      EXPECT_TRUE(out.commands.empty()) << "t " << t;
      continue;
    }
    ASSERT_EQ(out.commands.size(), 1u) << "hold at every state while frames are missing";
    const idl::Command& c = out.commands[0];
    EXPECT_EQ(c.mode, CommandMode::kVelocity);
    EXPECT_EQ(c.vx_mps, 0.0f);  // stop: never a stale velocity
    EXPECT_EQ(c.yaw_rate_dps, 0.0f);
    EXPECT_FLOAT_EQ(c.z_m, 0.6f);  // the last commanded height
    ++holds;
  }
  EXPECT_GT(holds, 20);
  EXPECT_EQ(warnings, 1);
  EXPECT_EQ(service.stats(3)->frame_timeouts, 1u);
  // Frames are back: flying on, and it says so.
  out.clear();
  service.on_depth(frame(3, 20 * kFramePeriodNs, 1900), &out);
  ASSERT_EQ(out.commands.size(), 1u);
  EXPECT_GT(out.commands[0].vx_mps, 0.0f);
  ASSERT_EQ(out.warnings.size(), 1u);
  EXPECT_NE(out.warnings[0].find("back"), std::string::npos);
}

TEST(AvoidService, GroundLandAndStopSilenceItUntilTheNextTakeOff) {
  for (const CommandMode stop : {CommandMode::kLand, CommandMode::kEmergencyStop}) {
    AvoidService service({});
    AvoidOutput out;
    service.on_state(state(4, FlightMode::kFlying, 0), &out);
    service.on_depth(frame(4, kFramePeriodNs, 1900), &out);
    ASSERT_EQ(out.commands.size(), 1u);
    service.on_command(ground(4, stop), &out);
    out.clear();
    service.on_depth(frame(4, 2 * kFramePeriodNs, 1900), &out);
    service.on_state(state(4, FlightMode::kFlying, 20 * kFramePeriodNs), &out);  // no hold either
    EXPECT_TRUE(out.commands.empty()) << "a velocity setpoint would override the ground's stop";
    // A ground take-off starts a fresh flight.
    service.on_command(ground(4, CommandMode::kTakeOff), &out);
    out.clear();
    service.on_depth(frame(4, 21 * kFramePeriodNs, 1900), &out);
    EXPECT_EQ(out.commands.size(), 1u);
  }
}

TEST(AvoidService, OwnCommandsAreIgnored) {
  AvoidService service({});
  AvoidOutput out;
  service.on_state(state(5, FlightMode::kFlying, 0), &out);
  idl::Command own = ground(5, CommandMode::kLand);
  own.source_id = 1;  // ours, echoed back by the command topic
  service.on_command(own, &out);
  service.on_depth(frame(5, kFramePeriodNs, 1900), &out);
  EXPECT_EQ(out.commands.size(), 1u);
}

TEST(AvoidService, TakeOffResetsTheCore) {
  // After a ground climb the height setpoint has moved; a new take-off starts from cruise.
  AvoidService service({});
  AvoidOutput out;
  service.on_state(state(6, FlightMode::kFlying, 0), &out);
  idl::DepthFrame floor_close = frame(6, 0, 300, 0, 8);
  for (auto& s : floor_close.status) s = 255;
  for (int col = 0; col < 8; ++col) {  // a floor group in rows 6-7, 0.3 m: climb
    for (int row = 6; row < 8; ++row) {
      const auto i = static_cast<std::size_t>(row * 8 + col);
      floor_close.distance_mm[i] = 300;
      floor_close.nb_target[i] = 1;
      floor_close.status[i] = 5;
    }
  }
  for (int k = 1; k <= 10; ++k) {
    floor_close.drone_stamp_ns = static_cast<std::uint64_t>(k) * kFramePeriodNs;
    out.clear();
    service.on_depth(floor_close, &out);
  }
  ASSERT_EQ(out.commands.size(), 1u);
  EXPECT_GT(out.commands[0].z_m, onboard::AvoidanceParams{}.default_height_m + 0.05f);
  service.on_command(ground(6, CommandMode::kTakeOff), &out);
  out.clear();
  service.on_depth(frame(6, 20 * kFramePeriodNs, 1900), &out);
  ASSERT_EQ(out.commands.size(), 1u);
  EXPECT_FLOAT_EQ(out.commands[0].z_m, onboard::AvoidanceParams{}.default_height_m);
}

TEST(AvoidService, LowBatteryLandsOnceAndAutoTakeOffOnlyWhenAsked) {
  AvoidServiceConfig config;
  config.auto_takeoff = true;
  AvoidService service(config);
  AvoidOutput out;
  service.on_state(state(8, FlightMode::kLanded, 0), &out);
  ASSERT_EQ(out.commands.size(), 1u);
  EXPECT_EQ(out.commands[0].mode, CommandMode::kTakeOff);
  out.clear();
  service.on_state(state(8, FlightMode::kLanded, kStatePeriodNs), &out);
  EXPECT_TRUE(out.commands.empty()) << "one take-off";
  int lands = 0;
  for (int k = 1; k <= 15 * 8; ++k) {  // 8 s at 3.1 V
    const std::uint64_t t = static_cast<std::uint64_t>(k) * kFramePeriodNs;
    out.clear();
    service.on_state(state(8, FlightMode::kFlying, t, 3.1f), &out);
    service.on_depth(frame(8, t, 1900), &out);
    for (const auto& c : out.commands) lands += c.mode == CommandMode::kLand ? 1 : 0;
  }
  EXPECT_EQ(lands, 1);
}

TEST(AvoidService, WithAcksEveryFrameGetsExactlyOneCommandWithItsStamp) {
  AvoidServiceConfig config;
  config.ack_every_frame = true;
  AvoidService service(config);
  AvoidOutput out;
  // Landed: nothing to decide, an idle ack.
  service.on_state(state(9, FlightMode::kLanded, 0), &out);
  service.on_depth(frame(9, kFramePeriodNs, 1900), &out);
  ASSERT_EQ(out.commands.size(), 1u);
  EXPECT_EQ(out.commands[0].mode, CommandMode::kIdle);
  EXPECT_EQ(out.commands[0].stamp_ns, kFramePeriodNs);
  // Flying: the velocity command is the ack.
  out.clear();
  service.on_state(state(9, FlightMode::kFlying, 2 * kFramePeriodNs), &out);
  service.on_depth(frame(9, 2 * kFramePeriodNs, 1900), &out);
  ASSERT_EQ(out.commands.size(), 1u);
  EXPECT_EQ(out.commands[0].mode, CommandMode::kVelocity);
  EXPECT_EQ(out.commands[0].stamp_ns, 2 * kFramePeriodNs);
}

TEST(AvoidService, ARepeatedFrameGetsTheSameAnswerWithoutDecidingTwice) {
  AvoidService service({});
  AvoidOutput first, again;
  service.on_state(state(10, FlightMode::kFlying, 0), &first);
  const idl::DepthFrame f = frame(10, kFramePeriodNs, 600, 0, 3, 1);  // close, left: hard turn
  service.on_depth(f, &first);
  service.on_depth(f, &again);  // retransmitted
  ASSERT_EQ(first.commands.size(), 1u);
  ASSERT_EQ(again.commands.size(), 1u);
  EXPECT_EQ(again.commands[0], first.commands[0]);
  EXPECT_TRUE(again.decisions.empty());
  EXPECT_EQ(service.stats(10)->frames, 1u);  // decided once
}

AvoidServiceConfig with_sender(std::uint32_t sender) {
  AvoidServiceConfig config;
  config.sender = sender;
  return config;
}

/// A velocity command of another avoidance participant (source 1) for `drone`.
idl::Command from_other_avoid(std::uint16_t drone, std::uint32_t sender, std::uint32_t seq,
                              std::uint64_t stamp_ns) {
  idl::Command c{};
  c.drone_id = drone;
  c.mode = CommandMode::kVelocity;
  c.source_id = 1;
  c.sender = sender;
  c.seq = seq;
  c.stamp_ns = stamp_ns;
  return c;
}

TEST(AvoidService, ASecondParticipantForTheSameDroneStandsByAndTakesOverWhenTheFirstGoesSilent) {
  AvoidService first(with_sender(0x200));
  AvoidService second(with_sender(0x100));  // a lower sender id does not outrank history
  AvoidOutput out1;
  AvoidOutput out2;
  first.on_state(state(9, FlightMode::kFlying, 0), &out1);
  second.on_state(state(9, FlightMode::kFlying, 0), &out2);
  std::vector<idl::Command> from_first;
  for (std::uint64_t k = 1; k <= 5; ++k) {
    out1.clear();
    first.on_depth(frame(9, k * kFramePeriodNs, 1900), &out1);
    ASSERT_EQ(out1.commands.size(), 1u);
    EXPECT_EQ(out1.commands[0].sender, 0x200u);
    from_first.push_back(out1.commands[0]);
  }
  // The second one starts and hears the first before it has said anything itself.
  out2.clear();
  second.on_command(from_first.back(), &out2);
  ASSERT_EQ(out2.warnings.size(), 1u);
  EXPECT_NE(out2.warnings[0].find("standing by"), std::string::npos) << out2.warnings[0];
  EXPECT_NE(out2.warnings[0].find("00000200"), std::string::npos) << out2.warnings[0];
  EXPECT_TRUE(second.standing_by(9));
  for (std::uint64_t k = 6; k <= 8; ++k) {
    out1.clear();
    out2.clear();
    first.on_depth(frame(9, k * kFramePeriodNs, 1900), &out1);
    second.on_depth(frame(9, k * kFramePeriodNs, 1900), &out2);
    second.on_state(state(9, FlightMode::kFlying, k * kFramePeriodNs + 1), &out2);
    ASSERT_EQ(out1.commands.size(), 1u);
    EXPECT_TRUE(out2.commands.empty()) << "two controllers would fight";
    EXPECT_TRUE(out2.decisions.empty());
    second.on_command(out1.commands[0], &out2);
    EXPECT_TRUE(out2.warnings.empty()) << "reported once, not per command";
  }
  // The first dies after frame 8: 1 s (takeover_after_s) later the second takes over.
  out2.clear();
  second.on_depth(frame(9, 20 * kFramePeriodNs, 1900), &out2);
  EXPECT_TRUE(out2.commands.empty()) << "0.8 s of silence is not yet a loss (a hiccup)";
  out2.clear();
  second.on_depth(frame(9, 24 * kFramePeriodNs, 1900), &out2);
  ASSERT_EQ(out2.commands.size(), 1u);
  EXPECT_EQ(out2.commands[0].mode, CommandMode::kVelocity);
  EXPECT_GT(out2.commands[0].vx_mps, 0.0f);
  ASSERT_EQ(out2.warnings.size(), 1u);
  EXPECT_NE(out2.warnings[0].find("taking over"), std::string::npos);
  EXPECT_FALSE(second.standing_by(9));
  EXPECT_EQ(second.stats(9)->standby_episodes, 1u);
  EXPECT_EQ(second.stats(9)->takeovers, 1u);
  // The restarted first one (fresh history) now stands by for the second.
  AvoidService restarted(with_sender(0x200));
  AvoidOutput out3;
  restarted.on_command(out2.commands[0], &out3);
  EXPECT_TRUE(restarted.standing_by(9));
}

TEST(AvoidService, AStandbyCountsSilenceOnlyWhileTheDroneFliesAndSurvivesAClockReset) {
  AvoidService standby(with_sender(0x100));
  AvoidOutput out;
  standby.on_state(state(3, FlightMode::kFlying, 0), &out);
  const idl::Command leader = from_other_avoid(3, 0x200, 500, 100 * kFramePeriodNs);
  standby.on_command(leader, &out);
  ASSERT_TRUE(standby.standing_by(3));
  // Landed by the ground: nobody commands it, which is no reason to take over.
  standby.on_command(ground(3, CommandMode::kLand), &out);
  for (std::uint64_t k = 101; k <= 140; ++k) {
    out.clear();
    standby.on_depth(frame(3, k * kFramePeriodNs, 1900), &out);
    EXPECT_TRUE(out.commands.empty());
  }
  EXPECT_TRUE(standby.standing_by(3));
  // A new simulation (the clock starts again at 0) with a take-off, and the leader is gone:
  // the standby takes over after 1 s of the new clock, not never.
  standby.on_command(ground(3, CommandMode::kTakeOff), &out);
  bool took_over = false;
  for (std::uint64_t k = 1; k <= 20 && !took_over; ++k) {
    out.clear();
    standby.on_state(state(3, FlightMode::kFlying, k * kFramePeriodNs - 1), &out);
    standby.on_depth(frame(3, k * kFramePeriodNs, 1900), &out);
    took_over = !standby.standing_by(3);
    if (took_over) {
      EXPECT_GE(k, 15u) << "took over before 1 s of silence";
      EXPECT_EQ(out.commands.size(), 1u);
    }
  }
  EXPECT_TRUE(took_over);
}

TEST(AvoidService, AnOtherThatKeepsCommandingDespiteHistoryIsSettledByTheLowerSenderId) {
  // Both judged "I keep flying" at first contact (each saw the counts at another moment).
  for (const std::uint32_t other_sender : {0x05u, 0x50u}) {
    AvoidService service(with_sender(0x30));
    AvoidOutput out;
    service.on_state(state(4, FlightMode::kFlying, 0), &out);
    for (std::uint64_t k = 1; k <= 10; ++k)
      service.on_depth(frame(4, k * kFramePeriodNs, 1900), &out);
    idl::Command other = from_other_avoid(4, other_sender, 1, 10 * kFramePeriodNs);
    service.on_command(other, &out);
    EXPECT_FALSE(service.standing_by(4)) << "history: this one has sent more";
    other.seq = 12;
    other.stamp_ns = 20 * kFramePeriodNs;  // still at it 0.67 s later
    service.on_command(other, &out);
    EXPECT_EQ(service.standing_by(4), other_sender < 0x30u) << std::hex << other_sender;
  }
}

TEST(AvoidService, TwoParticipantsStartingTogetherAgreeOnOneByTheLowerSenderId) {
  AvoidService a(with_sender(0x10));
  AvoidService b(with_sender(0x20));
  AvoidOutput out_a;
  AvoidOutput out_b;
  a.on_state(state(2, FlightMode::kFlying, 0), &out_a);
  b.on_state(state(2, FlightMode::kFlying, 0), &out_b);
  a.on_depth(frame(2, kFramePeriodNs, 1900), &out_a);
  b.on_depth(frame(2, kFramePeriodNs, 1900), &out_b);
  ASSERT_EQ(out_a.commands.size(), 1u);
  ASSERT_EQ(out_b.commands.size(), 1u);
  const idl::Command ca = out_a.commands[0];
  const idl::Command cb = out_b.commands[0];
  // Each hears the other's first command only after sending its second (a frame late): the
  // counts differ by one either way, yet they must still agree.
  a.on_depth(frame(2, 2 * kFramePeriodNs, 1900), &out_a);
  b.on_depth(frame(2, 2 * kFramePeriodNs, 1900), &out_b);
  out_a.clear();
  out_b.clear();
  a.on_command(cb, &out_a);
  b.on_command(ca, &out_b);
  EXPECT_FALSE(a.standing_by(2));
  EXPECT_TRUE(b.standing_by(2));
  ASSERT_EQ(out_a.warnings.size(), 1u);
  EXPECT_NE(out_a.warnings[0].find("keeps flying"), std::string::npos);
  out_a.clear();
  out_b.clear();
  a.on_depth(frame(2, 3 * kFramePeriodNs, 1900), &out_a);
  b.on_depth(frame(2, 3 * kFramePeriodNs, 1900), &out_b);
  EXPECT_EQ(out_a.commands.size(), 1u);
  EXPECT_TRUE(out_b.commands.empty());
}

idl::DroneState at(std::uint16_t id, float x, float y, float yaw_deg, std::uint64_t t,
                   idl::PositionFrame frame = idl::PositionFrame::kWorld) {
  idl::DroneState s = state(id, FlightMode::kFlying, t);
  s.position_m = {x, y, 0.6f};
  s.yaw_deg = yaw_deg;
  s.position_frame = frame;
  return s;
}

/// An empty view: nothing in range, the core flies on at its shaped speed.
idl::DepthFrame clear_view(std::uint16_t id, std::uint64_t t) {
  idl::DepthFrame f = frame(id, t, 1900, 0, 0);
  return f;
}

/// The command drone 1 gets after 10 frames with drone 2 placed at (x, y), facing yaw2; both
/// report positions in `frame` (drone 2 in `frame2`). Warnings and stats go to the pointers.
idl::Command guarded(float x2, float y2, bool guard, float yaw2 = 180.0f,
                     idl::PositionFrame frame = idl::PositionFrame::kWorld,
                     idl::PositionFrame frame2 = idl::PositionFrame::kWorld,
                     std::vector<std::string>* warnings = nullptr,
                     AvoidService::DroneStats* stats = nullptr) {
  AvoidServiceConfig config;
  config.swarm.enabled = guard;
  AvoidService service(config);
  AvoidOutput out;
  idl::Command last{};
  for (std::uint64_t k = 1; k <= 10; ++k) {
    out.clear();
    service.on_state(at(1, 0.0f, 0.0f, 0.0f, k * kFramePeriodNs - 1, frame), &out);
    service.observe_state(at(2, x2, y2, yaw2, k * kFramePeriodNs - 1, frame2));
    service.on_depth(clear_view(1, k * kFramePeriodNs), &out);
    if (!out.commands.empty()) last = out.commands.back();
    if (warnings) warnings->insert(warnings->end(), out.warnings.begin(), out.warnings.end());
  }
  if (stats) *stats = *service.stats(1);
  return last;
}

// Regression (issue 14): the guard compared flow-deck positions as if they shared a frame, and
// nobody said so. Now only positions that can be compared count, and flying in a swarm without
// the shared world frame is warned about once and counted on every frame.
TEST(AvoidService, SwarmGuardComparesOnlyComparablePositionsAndWarnsOfASwarmWithoutASharedFrame) {
  using idl::PositionFrame;
  const idl::Command free = guarded(5.0f, 0.0f, true);
  std::vector<std::string> warnings;
  AvoidService::DroneStats stats;
  // In the world frame: slowed for the drone 0.9 m ahead, no warning, nothing blind.
  const idl::Command world = guarded(0.9f, 0.0f, true, 180.0f, PositionFrame::kWorld,
                                     PositionFrame::kWorld, &warnings, &stats);
  EXPECT_LT(world.vx_mps, free.vx_mps);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(stats.blind_frames, 0u);
  // An unknown frame means nothing: not slowed (the sensor alone), warned once, all blind.
  warnings.clear();
  const idl::Command unknown = guarded(0.9f, 0.0f, true, 180.0f, PositionFrame::kWorld,
                                       PositionFrame::kUnknown, &warnings, &stats);
  EXPECT_FLOAT_EQ(unknown.vx_mps, free.vx_mps);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("without a shared position frame"), std::string::npos);
  EXPECT_EQ(stats.blind_frames, stats.frames);
  EXPECT_GT(stats.frames, 0u);
  // Odometry: used as a best effort (slowed), but still warned about and counted as blind.
  warnings.clear();
  const idl::Command odometry = guarded(0.9f, 0.0f, true, 180.0f, PositionFrame::kOdometry,
                                        PositionFrame::kOdometry, &warnings, &stats);
  EXPECT_LT(odometry.vx_mps, free.vx_mps);
  EXPECT_EQ(warnings.size(), 1u);
  EXPECT_EQ(stats.blind_frames, stats.frames);
}

TEST(AvoidService, SwarmGuardSlowsForADroneAheadAndStopsInsideTheStopDistance) {
  const idl::Command free = guarded(5.0f, 0.0f, true);  // far away
  const idl::Command off = guarded(0.9f, 0.0f, false);
  EXPECT_GT(free.vx_mps, 0.3f);
  EXPECT_FLOAT_EQ(off.vx_mps, free.vx_mps) << "guard off: the paper policy alone";
  const idl::Command slowed = guarded(0.9f, 0.0f, true);  // between stop (0.6) and slow (1.2)
  EXPECT_LT(slowed.vx_mps, 0.6f * free.vx_mps);
  EXPECT_GT(slowed.vx_mps, 0.0f);
  const idl::Command stopped = guarded(0.5f, 0.0f, true);
  EXPECT_FLOAT_EQ(stopped.vx_mps, 0.0f);
  // Head-on, it turns right (negative yaw rate) to pass, as the other one will.
  EXPECT_LT(stopped.yaw_rate_dps, free.yaw_rate_dps - 20.0f);
}

TEST(AvoidService, SwarmGuardTurnsAwayFromTheSideTheOtherDroneIsOn) {
  const idl::Command free = guarded(5.0f, 0.0f, true);
  const idl::Command left = guarded(0.6f, 0.5f, true);    // ahead-left
  const idl::Command right = guarded(0.6f, -0.5f, true);  // ahead-right
  EXPECT_LT(left.yaw_rate_dps, free.yaw_rate_dps - 10.0f) << "turns right, away";
  EXPECT_GT(right.yaw_rate_dps, free.yaw_rate_dps + 10.0f) << "turns left, away";
  // Behind: not this drone's to avoid (the other one has it ahead).
  const idl::Command behind = guarded(-0.5f, 0.0f, true);
  EXPECT_FLOAT_EQ(behind.vx_mps, free.vx_mps);
  EXPECT_FLOAT_EQ(behind.yaw_rate_dps, free.yaw_rate_dps);
}

// Regression (issue 16): two drones stopped side by side in a maze corner drifted together at
// 1-2 cm/s over 12 s until they touched; the guard only slowed and turned. Inside the personal
// space it now steps apart, away from the other one, whichever side it is on.
TEST(AvoidService, SwarmGuardStepsApartFromADroneInsideItsPersonalSpace) {
  const idl::Command free = guarded(5.0f, 0.0f, true);
  EXPECT_FLOAT_EQ(free.vy_mps, 0.0f);
  const idl::Command left = guarded(0.0f, 0.25f, true);    // alongside, on the left
  const idl::Command right = guarded(0.0f, -0.25f, true);  // alongside, on the right
  const idl::Command behind = guarded(-0.25f, 0.0f, true);
  EXPECT_LT(left.vy_mps, -0.01f) << "moves right, away";
  EXPECT_GT(right.vy_mps, 0.01f) << "moves left, away";
  EXPECT_GT(behind.vx_mps, free.vx_mps) << "moves on, away from the one behind";
  const idl::Command ahead = guarded(0.25f, 0.0f, true);
  EXPECT_LT(ahead.vx_mps, -0.01f) << "backs off the one ahead";
  EXPECT_GE(ahead.vx_mps, -0.1f) << "slowly: backwards is blind";
  // Just outside the personal space: no sideways step.
  EXPECT_FLOAT_EQ(guarded(0.0f, 0.36f, true).vy_mps, 0.0f);
}

TEST(AvoidService, ANewcomerThatCannotHearTheIncumbentYetDoesNotDisplaceIt) {
  // Discovery is not symmetric: the incumbent hears the newcomer seconds before the newcomer
  // hears it. The incumbent keeps flying meanwhile, even against a lower sender id; only a
  // newcomer that still commands after 10 s (a one-way link) is settled by the sender id.
  AvoidService incumbent(with_sender(0x30));
  AvoidOutput out;
  incumbent.on_state(state(4, FlightMode::kFlying, 0), &out);
  for (std::uint64_t k = 1; k <= 300; ++k)
    incumbent.on_depth(frame(4, k * kFramePeriodNs, 1900), &out);
  for (std::uint32_t n = 1; n <= 140; ++n) {  // 9.3 s of the newcomer's stream
    incumbent.on_command(from_other_avoid(4, 0x05, n, (300 + n) * kFramePeriodNs), &out);
    ASSERT_FALSE(incumbent.standing_by(4)) << "displaced by a newcomer at its command " << n;
  }
  // 10.6 s after first contact.
  incumbent.on_command(from_other_avoid(4, 0x05, 160, 460 * kFramePeriodNs), &out);
  EXPECT_TRUE(incumbent.standing_by(4)) << "two controllers for good";
}

}  // namespace
}  // namespace tofpilot::avoid
