// SPDX-License-Identifier: Apache-2.0
// TOC, log and parameter codecs (crtp.md §8-10): documented layouts, the 26-byte limit, FP16,
// the 24-bit stamp wrap, the clock offset filter, and parsers that refuse what is malformed.
#include "tofpilot/protocol/crazyflie_protocol.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace tofpilot::protocol {
namespace {

CrtpPacket packet(CrtpPort port, std::uint8_t channel, std::vector<std::uint8_t> bytes) {
  return *make_packet(port, channel, bytes);
}

TEST(CrazyflieProtocol, TocRequestsAndReplies) {
  const CrtpPacket info = toc_info_request(CrtpPort::kLog);
  EXPECT_EQ(info.port, 5);
  EXPECT_EQ(info.channel, 0);
  ASSERT_EQ(info.size, 1);
  EXPECT_EQ(info.payload[0], 0x03);
  const CrtpPacket item = toc_item_request(CrtpPort::kParam, 0x0102);
  EXPECT_EQ(item.port, 2);
  EXPECT_EQ(std::vector<std::uint8_t>(item.data().begin(), item.data().end()),
            (std::vector<std::uint8_t>{0x02, 0x02, 0x01}));

  const auto parsed_info =
      parse_toc_info(packet(CrtpPort::kLog, 0, {0x03, 0x11, 0x00, 0x78, 0x56, 0x34, 0x12, 16, 128}),
                     CrtpPort::kLog);
  ASSERT_TRUE(parsed_info);
  EXPECT_EQ(parsed_info->count, 17);
  EXPECT_EQ(parsed_info->crc, 0x12345678u);
  EXPECT_EQ(parsed_info->max_blocks, 16);
  EXPECT_FALSE(parse_toc_info(packet(CrtpPort::kLog, 0, {0x03, 0x11}), CrtpPort::kLog));
  EXPECT_FALSE(
      parse_toc_info(packet(CrtpPort::kParam, 0, {0x03, 1, 0, 0, 0, 0, 0}), CrtpPort::kLog))
      << "another port's reply";

  std::vector<std::uint8_t> bytes{0x02, 0x05, 0x00, 0x07};
  for (char c : std::string("pm")) bytes.push_back(static_cast<std::uint8_t>(c));
  bytes.push_back(0);
  for (char c : std::string("vbat")) bytes.push_back(static_cast<std::uint8_t>(c));
  bytes.push_back(0);
  const auto parsed_item = parse_toc_item(packet(CrtpPort::kLog, 0, bytes), CrtpPort::kLog);
  ASSERT_TRUE(parsed_item);
  EXPECT_EQ(parsed_item->id, 5);
  EXPECT_EQ(parsed_item->type, 7);
  EXPECT_EQ(parsed_item->full_name(), "pm.vbat");
  bytes.pop_back();  // the name is no longer terminated inside the packet
  EXPECT_FALSE(parse_toc_item(packet(CrtpPort::kLog, 0, bytes), CrtpPort::kLog));
  EXPECT_FALSE(parse_toc_item(packet(CrtpPort::kLog, 0, {0x02}), CrtpPort::kLog))
      << "the 1-byte out-of-range reply is not an item";
}

TEST(CrazyflieProtocol, LogBlocksHoldAtMost26ValueBytes) {
  std::vector<LogOp> six_floats(6, LogOp{1, 7});
  const auto ok = log_create_block(3, six_floats);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->port, 5);
  EXPECT_EQ(ok->channel, 1);
  EXPECT_EQ(ok->size, 2 + 6 * 3);
  EXPECT_EQ(ok->payload[0], 0x06);
  EXPECT_EQ(ok->payload[1], 3);
  six_floats.push_back({2, 7});  // 28 bytes: E2BIG
  EXPECT_FALSE(log_create_block(3, six_floats));
  std::vector<LogOp> ten_bytes(10, LogOp{1, 1});  // 10 bytes but 32 bytes of ops: no packet
  EXPECT_FALSE(log_create_block(3, ten_bytes));
  EXPECT_FALSE(log_create_block(3, std::vector<LogOp>{{1, 9}})) << "unknown type";

  const CrtpPacket start = log_start_block(3, 20);
  EXPECT_EQ(std::vector<std::uint8_t>(start.data().begin(), start.data().end()),
            (std::vector<std::uint8_t>{0x08, 3, 20, 0}));
  const auto reply = parse_log_control_reply(packet(CrtpPort::kLog, 1, {0x06, 3, 7}));
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->error, kErr2Big);
}

TEST(CrazyflieProtocol, LogDataAndValues) {
  const CrtpPacket data = packet(CrtpPort::kLog, 2, {4, 0x10, 0x20, 0x30, 0xFF, 0x7F});
  const auto d = parse_log_data(data);  // (values point into `data`)
  ASSERT_TRUE(d);
  EXPECT_EQ(d->block_id, 4);
  EXPECT_EQ(d->stamp24_ms, 0x302010u);
  EXPECT_EQ(read_log_value(d->values, 0, 5), 32767.0);  // int16
  EXPECT_EQ(read_log_value(d->values, 0, 4), -1.0);     // int8 0xFF
  EXPECT_FALSE(read_log_value(d->values, 0, 7)) << "a float would run past the end";
  EXPECT_FALSE(parse_log_data(packet(CrtpPort::kLog, 2, {4, 0, 0})));

  std::array<std::uint8_t, 4> buf{};
  EXPECT_EQ(write_log_value(-3.0, 4, buf), 1u);
  EXPECT_EQ(read_log_value(buf, 0, 4), -3.0);
  EXPECT_EQ(write_log_value(1e9, 2, buf), 2u);  // saturates, never undefined
  EXPECT_EQ(read_log_value(buf, 0, 2), 65535.0);
  EXPECT_EQ(write_log_value(1.0, 7, std::span<std::uint8_t>(buf).first(3)), 0u) << "no room";
}

TEST(CrazyflieProtocol, Fp16) {
  EXPECT_EQ(fp16_to_float(0x3C00), 1.0f);
  EXPECT_EQ(fp16_to_float(0xC000), -2.0f);
  EXPECT_EQ(fp16_to_float(0x7BFF), 65504.0f);
  EXPECT_EQ(fp16_to_float(0x0001), std::ldexp(1.0f, -24));  // smallest sub-normal
  EXPECT_TRUE(std::isinf(fp16_to_float(0x7C00)));
  EXPECT_TRUE(std::isnan(fp16_to_float(0x7E00)));
  EXPECT_EQ(float_to_fp16(1.0f), 0x3C00);
  EXPECT_EQ(float_to_fp16(-2.0f), 0xC000);
  EXPECT_EQ(float_to_fp16(1e6f), 0x7C00);
  for (float v : {0.0f, 0.5f, -30.0f, 179.9f, 3.3f, 1e-5f}) {
    EXPECT_NEAR(fp16_to_float(float_to_fp16(v)), v, std::fabs(v) * 1e-3f + 1e-7f) << v;
  }
}

TEST(CrazyflieProtocol, The24BitStampWrapsAndARebootStartsAgain) {
  Stamp24Unwrapper u;
  EXPECT_EQ(u.unwrap(1000), 1000u);
  EXPECT_EQ(u.unwrap(0xFFFFF0), 0xFFFFF0u);
  EXPECT_EQ(u.unwrap(0x10), (1u << 24) + 0x10u) << "wrapped after 4.66 h";
  EXPECT_EQ(u.unwrap(0x08), (1u << 24) + 0x08u) << "a late packet is not a reboot";
  EXPECT_EQ(u.reboots(), 0u);
  EXPECT_EQ(u.unwrap(500'000), (1u << 24) + 500'000u);
  EXPECT_EQ(u.unwrap(100), 100u) << "far back, not at the edge: a reboot";
  EXPECT_EQ(u.reboots(), 1u);
}

TEST(CrazyflieProtocol, ClockOffsetIsTheLeastDelayedSampleInTheWindow) {
  ClockOffsetEstimator c(1'000);
  EXPECT_FALSE(c.offset_ns());
  c.add(100, 0);    // 100 ns late
  c.add(230, 100);  // 130
  c.add(290, 200);  // 90: the best so far
  c.add(500, 380);  // 120
  EXPECT_EQ(c.offset_ns(), 90);
  c.add(1'400, 1'280);  // the 90 sample is out of the 1 us window now
  EXPECT_EQ(c.offset_ns(), 120);
}

TEST(CrazyflieProtocol, Parameters) {
  EXPECT_EQ(param_type_size(0x08), 1u);
  EXPECT_EQ(param_type_size(0x06), 4u);
  EXPECT_EQ(param_type_size(0x07), 8u);
  const auto w = param_write_request(0x0203, 0x06, 3.5);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->channel, 2);
  EXPECT_EQ(w->size, 6);
  const auto echo = parse_param_write_reply(*w, 0x06);
  ASSERT_TRUE(echo);
  EXPECT_EQ(echo->id, 0x0203);
  EXPECT_EQ(echo->value, 3.5);
  const auto refused = parse_param_write_reply(packet(CrtpPort::kParam, 2, {3, 2, 2}), 0x06);
  ASSERT_TRUE(refused);
  EXPECT_FALSE(refused->value);
  EXPECT_EQ(refused->error, 2);
  const auto read = parse_param_read_reply(packet(CrtpPort::kParam, 1, {3, 2, 0, 0xFE}), 0x00);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->value, -2.0);  // int8
  const auto missing = parse_param_read_reply(packet(CrtpPort::kParam, 1, {3, 2, kErrNoEnt}), 0x00);
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->error, kErrNoEnt);
  EXPECT_FALSE(missing->value);
  EXPECT_FALSE(param_write_request(1, 0x04, 1.0)) << "a 1-byte float is no type";
}

}  // namespace
}  // namespace tofpilot::protocol
