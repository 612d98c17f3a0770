// SPDX-License-Identifier: Apache-2.0
// The DDS-free CDR codec: round trips, the exact XCDR1 layout, XCDR2 and big-endian reading,
// and clear errors on malformed payloads. (tests/ and dds/test compare it with what both
// vendors put on the wire.)
#include "tofpilot/idl/cdr.hpp"

#include <cstring>

#include <gtest/gtest.h>

namespace tofpilot::idl::cdr {
namespace {

Command sample_command() {
  Command c;
  c.drone_id = 0x0102;
  c.mode = CommandMode::kVelocity;
  c.source_id = 1;
  c.sender = 0xA1B2C3D4;
  c.seq = 77;
  c.stamp_ns = 0x0011223344556677ULL;
  c.vx_mps = 0.5F;
  c.vy_mps = -0.25F;
  c.yaw_rate_dps = 30.0F;
  c.z_m = 0.4F;
  return c;
}

TEST(Cdr, CommandLayoutIsXcdr1LittleEndian) {
  const std::vector<std::uint8_t> p = encoded(sample_command());
  // header 4 + u16 u8 pad u16 pad2 u32 u32 u64 f32 x4 = 4 + 40
  ASSERT_EQ(p.size(), 44U);
  EXPECT_EQ(p[0], 0x00);
  EXPECT_EQ(p[1], 0x01);
  EXPECT_EQ(p[4], 0x02);  // drone_id LE
  EXPECT_EQ(p[5], 0x01);
  EXPECT_EQ(p[6], 2);  // mode
  EXPECT_EQ(p[7], 0);  // padding before source_id
  EXPECT_EQ(p[8], 1);  // source_id
  EXPECT_EQ(p[12], 0xD4);
  std::uint64_t stamp = 0;
  std::memcpy(&stamp, p.data() + 4 + 16, 8);  // u64 aligned to 8 in the body
  EXPECT_EQ(stamp, 0x0011223344556677ULL);
  EXPECT_EQ(peek_drone_id(p), 0x0102);
}

TEST(Cdr, EveryMessageRoundTrips) {
  DepthFrame f;
  f.drone_id = 3;
  f.sensor = Sensor::kBack;
  f.resolution = 8;
  f.seq = 9;
  f.drone_stamp_ns = 123456789;
  for (std::size_t i = 0; i < 64; ++i) {
    f.distance_mm[i] = static_cast<std::int16_t>(i * 37 - 100);
    f.status[i] = static_cast<std::uint8_t>(i % 3 == 0 ? 255 : 5);
    f.nb_target[i] = static_cast<std::uint8_t>(i % 2);
  }
  DepthFrame g;
  ASSERT_TRUE(decode(encoded(f), &g).ok());
  EXPECT_EQ(g, f);
  EXPECT_EQ(encoded(f).size(), max_encoded_size(MessageKind::kDepthFrame));

  Command c;
  ASSERT_TRUE(decode(encoded(sample_command()), &c).ok());
  EXPECT_EQ(c, sample_command());

  AvoidanceDecision d;
  d.drone_id = 5;
  d.branch = DecisionBranch::kCautionMove;
  d.has_target = true;
  d.target_min_distance_mm = -4;
  d.stamp_ns = 99;
  d.sp_yaw_rate_dps = -12.5F;
  AvoidanceDecision e;
  ASSERT_TRUE(decode(encoded(d), &e).ok());
  EXPECT_EQ(e, d);
}

// XCDR2 aligns 8-byte values to 4: SimClock's sim_time_ns sits at body offset 12, not 16.
TEST(Cdr, ReadsXcdr2AndBigEndian) {
  std::vector<std::uint8_t> le = {0x00, 0x07, 0x00, 0x00,  // CDR2_LE
                                  0x00, 0x00,              // drone_id 0
                                  0x01, 0x00,              // pacing paced, pad
                                  0x04, 0x00, 0x00, 0x00,  // drone_count 4, pad
                                  0x2A, 0x00, 0x00, 0x00,  // seq 42
                                  0x00, 0xCA, 0x9A, 0x3B, 0x00, 0x00, 0x00, 0x00,  // 1e9 ns
                                  0x05, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // wall 5
                                  0x00, 0x00, 0x00, 0x40};                         // rate 2.0
  SimClock s;
  ASSERT_TRUE(decode(le, &s).ok());
  EXPECT_EQ(s.pacing, ClockPacing::kPaced);
  EXPECT_EQ(s.drone_count, 4);
  EXPECT_EQ(s.seq, 42U);
  EXPECT_EQ(s.sim_time_ns, 1'000'000'000U);
  EXPECT_EQ(s.wall_stamp_ns, 5U);
  EXPECT_FLOAT_EQ(s.rate, 2.0F);

  // The same command, XCDR1 big-endian.
  std::vector<std::uint8_t> be = encoded(sample_command());
  be[1] = 0x00;
  auto swap = [&](std::ptrdiff_t at, std::ptrdiff_t n) {
    std::reverse(be.begin() + at, be.begin() + at + n);
  };
  swap(4, 2);
  swap(8, 2);
  swap(12, 4);
  swap(16, 4);
  swap(20, 8);
  for (std::ptrdiff_t at = 28; at < 44; at += 4) swap(at, 4);
  Command c;
  ASSERT_TRUE(decode(be, &c).ok());
  EXPECT_EQ(c, sample_command());
  EXPECT_EQ(peek_drone_id(be), 0x0102);
}

TEST(Cdr, MalformedPayloadsAreRefusedWithTheOffset) {
  Command c;
  const std::vector<std::uint8_t> good = encoded(sample_command());

  auto e = decode(std::span(good).first(3), &c);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().offset, 0U);
  EXPECT_NE(e.error().what.find("shorter than the 4-byte encapsulation header"), std::string::npos);

  e = decode(std::span(good).first(30), &c);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().what.find("payload ends inside field 'vx_mps'"), std::string::npos)
      << e.error().what;

  std::vector<std::uint8_t> bad = good;
  bad[1] = 0x09;  // D_CDR2_LE (appendable): not one of ours
  e = decode(bad, &c);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().what.find("unsupported encapsulation 0x0009"), std::string::npos)
      << e.error().what;

  bad = good;
  bad.resize(bad.size() + 8);
  e = decode(bad, &c);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().offset, 44U);
  EXPECT_NE(e.error().what.find("8 unexpected bytes"), std::string::npos) << e.error().what;

  bad = good;
  bad.resize(bad.size() + 3);  // padding is allowed
  EXPECT_TRUE(decode(bad, &c).ok());

  AvoidanceDecision d;
  std::vector<std::uint8_t> dp = encoded(d);
  dp[4 + 4] = 7;  // has_target: not a boolean
  e = decode(dp, &d);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().offset, 8U);
  EXPECT_NE(e.error().what.find("boolean field 'has_target' holds 7"), std::string::npos)
      << e.error().what;

  EXPECT_FALSE(peek_drone_id(std::span(good).first(5)));
}

TEST(Cdr, IdlTextsAreTheSchemaFiles) {
  for (const TopicInfo& t : kTopics) {
    const std::string_view text = idl_text(t.kind);
    const std::string_view short_name = t.type_name.substr(t.type_name.rfind(':') + 1);
    EXPECT_NE(text.find("struct " + std::string(short_name)), std::string_view::npos) << t.name;
    EXPECT_NE(text.find("module tofpilot"), std::string_view::npos);
    EXPECT_EQ(text.find("#include"), std::string_view::npos);
  }
}

}  // namespace
}  // namespace tofpilot::idl::cdr
