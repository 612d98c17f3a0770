// SPDX-License-Identifier: Apache-2.0
// The CRTP codec and the commands, byte for byte against ../shared/docs/crtp.md.
#include "tofpilot/protocol/crtp.hpp"

#include <cstring>
#include <vector>

#include <gtest/gtest.h>

namespace tofpilot::protocol {
namespace {

std::vector<std::uint8_t> wire(const CrtpPacket& p) {
  std::array<std::uint8_t, 1 + kCrtpMaxPayload> buf{};
  const std::size_t n = encode_crtp(p, buf);
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
}

float f32_at(const CrtpPacket& p, std::size_t offset) {
  return read_le<float>(p.data(), offset).value_or(-999.0f);
}

TEST(Crtp, HeaderCarriesPortLinkBitsAndChannel) {
  EXPECT_EQ(crtp_header(7, 0, 3), 0x7C);
  EXPECT_EQ(crtp_header(7, 0), 0x70);
  EXPECT_EQ(crtp_header(15, 3, 3), 0xFF);
  const std::uint8_t bytes[] = {0x5E, 1, 2};  // port 5, link bits 11, channel 2
  const CrtpDecoded d = decode_crtp(bytes);
  ASSERT_TRUE(d.packet);
  EXPECT_EQ(d.packet->port, 5);
  EXPECT_EQ(d.packet->link_bits, 3);
  EXPECT_EQ(d.packet->channel, 2);
  EXPECT_EQ(d.packet->size, 2);
  EXPECT_FALSE(d.packet->is_null());
}

TEST(Crtp, NullPacketsAreRecognisedWhateverTheLinkBits) {
  for (const int header : {0xF3, 0xF7, 0xFB, 0xFF}) {
    const auto h = static_cast<std::uint8_t>(header);
    const std::uint8_t bytes[] = {h};
    const CrtpDecoded d = decode_crtp(bytes);
    ASSERT_TRUE(d.packet);
    EXPECT_TRUE(d.packet->is_null()) << int{h};
  }
  const std::uint8_t echo[] = {0xF0};  // port 15 channel 0: the echo, not a null packet
  EXPECT_FALSE(decode_crtp(echo).packet->is_null());
}

TEST(Crtp, EmptyAndOversizedInputAreErrorsNotPackets) {
  EXPECT_FALSE(decode_crtp({}).packet);
  EXPECT_EQ(decode_crtp({}).error, CrtpError::kEmpty);
  std::vector<std::uint8_t> big(32, 0x11);
  const CrtpDecoded d = decode_crtp(big);
  EXPECT_FALSE(d.packet);
  EXPECT_EQ(d.error, CrtpError::kOversized);
  big.resize(31);
  EXPECT_TRUE(decode_crtp(big).packet) << "1 + 30 bytes is the largest packet";
  EXPECT_FALSE(make_packet(CrtpPort::kLog, 0, std::vector<std::uint8_t>(31)).has_value());
}

TEST(Crtp, EncodeDecodeRoundTrips) {
  const std::uint8_t bytes[] = {9, 8, 7};
  CrtpPacket p = *make_packet(CrtpPort::kParam, 1, bytes);
  p.link_bits = 2;
  const auto w = wire(p);
  EXPECT_EQ(w.size(), 4u);
  const CrtpDecoded d = decode_crtp(w);
  ASSERT_TRUE(d.packet);
  EXPECT_EQ(*d.packet, p);
}

TEST(Crtp, HoverType10MatchesTheDocumentedBytes) {
  // crtp.md §4.2: vx 0.2, vy 0, yaw rate +30, z 0.5 -> 7c 0a cd cc 4c 3e 00.. f0 41 00 00 00 3f
  CrtpPacket p = hover_setpoint(0.2f, 0.0f, 30.0f, 0.5f, FirmwareProtocol{12});
  p.link_bits = 3;
  const std::vector<std::uint8_t> expected = {0x7c, 0x0a, 0xcd, 0xcc, 0x4c, 0x3e, 0x00, 0x00, 0x00,
                                              0x00, 0x00, 0x00, 0xf0, 0x41, 0x00, 0x00, 0x00, 0x3f};
  EXPECT_EQ(wire(p), expected);
}

TEST(Crtp, LegacyHoverType5NegatesTheYawRate) {
  const CrtpPacket modern = hover_setpoint(0.1f, -0.2f, 45.0f, 0.6f, FirmwareProtocol{9});
  const CrtpPacket legacy = hover_setpoint(0.1f, -0.2f, 45.0f, 0.6f, FirmwareProtocol{8});
  EXPECT_EQ(modern.payload[0], 10);
  EXPECT_EQ(legacy.payload[0], 5);
  EXPECT_FLOAT_EQ(f32_at(modern, 9), 45.0f);
  EXPECT_FLOAT_EQ(f32_at(legacy, 9), -45.0f);
  EXPECT_FLOAT_EQ(f32_at(legacy, 1), 0.1f);
  EXPECT_FLOAT_EQ(f32_at(legacy, 5), -0.2f);
  EXPECT_FLOAT_EQ(f32_at(legacy, 13), 0.6f);
}

TEST(Crtp, CommandsHaveTheDocumentedPortsAndLayouts) {
  const CrtpPacket stop = stop_setpoint();
  EXPECT_EQ(stop.port, 7);
  EXPECT_EQ(stop.size, 1);
  EXPECT_EQ(stop.payload[0], 0);
  const CrtpPacket notify = notify_setpoint_stop();
  EXPECT_EQ(notify.port, 7);
  EXPECT_EQ(notify.channel, 1);
  EXPECT_EQ(notify.size, 5);
  const CrtpPacket takeoff = high_level_takeoff(0.5f, 2.0f);
  EXPECT_EQ(takeoff.port, 8);
  EXPECT_EQ(takeoff.size, 15) << "cmd + TAKEOFF_2's 14 bytes";
  EXPECT_EQ(takeoff.payload[0], 7);
  EXPECT_FLOAT_EQ(f32_at(takeoff, 2), 0.5f);
  EXPECT_EQ(takeoff.payload[10], 1) << "use the current yaw";
  EXPECT_FLOAT_EQ(f32_at(takeoff, 11), 2.0f);
  EXPECT_EQ(high_level_land(0.0f, 2.0f).payload[0], 8);
  const CrtpPacket estop_new = emergency_stop(FirmwareProtocol{12});
  EXPECT_EQ(estop_new.port, 9);
  EXPECT_EQ(estop_new.channel, 1);
  EXPECT_EQ(estop_new.payload[0], 0x03);
  const CrtpPacket estop_old = emergency_stop(FirmwareProtocol{11});
  EXPECT_EQ(estop_old.port, 6);
  EXPECT_EQ(estop_old.channel, 1);
  EXPECT_EQ(estop_old.payload[0], 3);
}

TEST(Crtp, ProtocolVersionQueryAndReply) {
  const CrtpPacket q = protocol_version_request();
  EXPECT_EQ(q.port, 13);
  EXPECT_EQ(q.channel, 1);
  EXPECT_EQ(q.size, 1);
  const std::uint8_t reply[] = {0xD1, 0x00, 11};
  EXPECT_EQ(parse_protocol_version(*decode_crtp(reply).packet), 11);
  const std::uint8_t short_reply[] = {0xD1, 0x00};
  EXPECT_FALSE(parse_protocol_version(*decode_crtp(short_reply).packet));
  const std::uint8_t firmware_reply[] = {0xD1, 0x01, 'x'};
  EXPECT_FALSE(parse_protocol_version(*decode_crtp(firmware_reply).packet));
}

TEST(Crtp, ReadLeNeverReadsPastTheEnd) {
  const std::uint8_t b[] = {1, 2, 3};
  EXPECT_EQ(read_le<std::uint16_t>(b, 1), 0x0302);
  EXPECT_FALSE(read_le<std::uint16_t>(b, 2));
  EXPECT_FALSE(read_le<std::uint32_t>(b, 0));
  EXPECT_FALSE(read_le<std::uint8_t>(b, 4));
}

}  // namespace
}  // namespace tofpilot::protocol
