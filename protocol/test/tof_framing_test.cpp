// SPDX-License-Identifier: Apache-2.0
// The app-channel ToF framing: round trips at both resolutions, any chunk order, and every
// kind of loss or damage counted and dropped, never delivered.
#include "tofpilot/protocol/tof_framing.hpp"

#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace tofpilot::protocol {
namespace {

TofFrameData sample(std::uint8_t resolution, std::uint32_t ms, std::mt19937& rng) {
  TofFrameData f;
  f.resolution = resolution;
  f.sensor = static_cast<std::uint8_t>(rng() % 2);
  f.drone_ms = ms;
  const std::size_t n = std::size_t{resolution} * resolution;
  for (std::size_t z = 0; z < n; ++z) {
    f.distance_mm[z] = static_cast<std::int16_t>(static_cast<int>(rng() % 5000) - 100);
    f.status[z] = static_cast<std::uint8_t>(rng() % 256);
    f.nb_target[z] = static_cast<std::uint8_t>(rng() % 2);
  }
  return f;
}

std::vector<CrtpPacket> chunks(const TofFrameData& f, std::uint8_t seq) {
  std::array<CrtpPacket, kTofMaxChunks> out{};
  const std::size_t n = encode_tof_frame(f, seq, out);
  return {out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n)};
}

TEST(TofFraming, A8x8FrameIs8ChunksWithinThePayloadBound) {
  std::mt19937 rng(1);
  const auto c = chunks(sample(8, 1234, rng), 0);
  EXPECT_EQ(tof_body_bytes(8), 206u);
  ASSERT_EQ(c.size(), 8u);
  for (const CrtpPacket& p : c) {
    EXPECT_LE(p.size, kCrtpMaxPayload);
    EXPECT_EQ(p.port, 13);
    EXPECT_EQ(p.channel, 2);
  }
  EXPECT_EQ(chunks(sample(4, 1, rng), 0).size(), 2u);
  TofFrameData bad;
  bad.resolution = 6;
  EXPECT_TRUE(chunks(bad, 0).empty());
}

TEST(TofFraming, FramesRoundTripInAnyChunkOrder) {
  std::mt19937 rng(2);
  TofReassembler r;
  for (std::uint32_t k = 0; k < 200; ++k) {
    const TofFrameData f = sample(k % 3 == 0 ? 4 : 8, 1000 + 67 * k, rng);
    auto c = chunks(f, static_cast<std::uint8_t>(k));  // wraps at 256 too
    std::shuffle(c.begin(), c.end(), rng);
    std::optional<TofFrameData> got;
    for (std::size_t i = 0; i < c.size(); ++i) {
      got = r.push(c[i]);
      EXPECT_EQ(got.has_value(), i + 1 == c.size());
    }
    ASSERT_TRUE(got);
    EXPECT_EQ(*got, f);
  }
  EXPECT_EQ(r.counters().frames, 200u);
  EXPECT_EQ(r.counters().frames_lost, 0u);
  EXPECT_EQ(r.counters().chunks_bad, 0u);
}

TEST(TofFraming, AMissingChunkLosesThatFrameAndTheNextIsFine) {
  std::mt19937 rng(3);
  TofReassembler r;
  auto a = chunks(sample(8, 10, rng), 1);
  a.erase(a.begin() + 3);
  for (const auto& p : a) EXPECT_FALSE(r.push(p));
  const TofFrameData b = sample(8, 20, rng);
  std::optional<TofFrameData> got;
  for (const auto& p : chunks(b, 2)) got = r.push(p);
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, b);
  EXPECT_EQ(r.counters().frames_lost, 1u);
  EXPECT_EQ(r.counters().frames, 1u);
}

TEST(TofFraming, SkippedSequenceNumbersCountAsLostFrames) {
  std::mt19937 rng(4);
  TofReassembler r;
  for (const int seq : {10, 11, 15}) {  // 12, 13, 14 never came
    const auto s = static_cast<std::uint8_t>(seq);
    for (const auto& p : chunks(sample(4, s, rng), s)) r.push(p);
  }
  EXPECT_EQ(r.counters().frames, 3u);
  EXPECT_EQ(r.counters().frames_lost, 3u);
}

TEST(TofFraming, DuplicateAndLateChunksAreCountedAndDropped) {
  std::mt19937 rng(5);
  TofReassembler r;
  const auto a = chunks(sample(8, 1, rng), 7);
  EXPECT_FALSE(r.push(a[0]));
  EXPECT_FALSE(r.push(a[0]));
  EXPECT_EQ(r.counters().chunks_duplicate, 1u);
  std::optional<TofFrameData> got;
  for (std::size_t i = 1; i < a.size(); ++i) got = r.push(a[i]);
  ASSERT_TRUE(got);
  EXPECT_FALSE(r.push(a[2])) << "a late copy of a finished frame must not start a new one";
  EXPECT_EQ(r.counters().chunks_stale, 1u);
  EXPECT_EQ(r.counters().frames_lost, 0u);
}

TEST(TofFraming, MalformedChunksAreCountedNeverDelivered) {
  std::mt19937 rng(6);
  TofReassembler r;
  auto a = chunks(sample(8, 1, rng), 3);
  CrtpPacket too_short = a[0];
  too_short.size = 2;
  CrtpPacket bad_index = a[0];
  bad_index.payload[1] = static_cast<std::uint8_t>((9 << 4) | 8);  // index 9 of 8
  CrtpPacket zero_count = a[0];
  zero_count.payload[1] = 0;
  CrtpPacket short_middle = a[2];
  short_middle.size = 20;  // only the last chunk may be short
  for (const CrtpPacket& p : {too_short, bad_index, zero_count, short_middle}) {
    EXPECT_FALSE(r.push(p));
  }
  EXPECT_EQ(r.counters().chunks_bad, 4u);
  // Every chunk present but the body says resolution 6: dropped, counted.
  a[0].payload[2] = 6;
  std::optional<TofFrameData> got;
  for (const auto& p : a) got = r.push(p);
  EXPECT_FALSE(got);
  EXPECT_EQ(r.counters().chunks_bad, 5u);
  EXPECT_EQ(r.counters().frames, 0u);
  // Packets on other ports or channels are not ours and not counted.
  CrtpPacket other = a[1];
  other.channel = 1;
  EXPECT_FALSE(r.push(other));
  EXPECT_EQ(r.counters().chunks_bad, 5u);
}

}  // namespace
}  // namespace tofpilot::protocol
