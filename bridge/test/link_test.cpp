// SPDX-License-Identifier: Apache-2.0
// Link URIs (good ones and every kind of bad one) and the UDP link over loopback: one datagram
// per packet, null and malformed datagrams dropped and counted, a closed port noticed.
// Opens sockets: runs inside tools/netns-run.
#include "tofpilot/bridge/link.hpp"

#include <unistd.h>

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "tofpilot/bridge/crazyradio.hpp"

namespace tofpilot::bridge {
namespace {

using namespace std::chrono_literals;

TEST(LinkUri, RadioUrisWithDefaultsAndOptions) {
  auto p = parse_link_uri("radio://0/80/2M/E7E7E7E7E7");
  ASSERT_TRUE(p.uri) << p.error;
  EXPECT_EQ(p.uri->kind, LinkUri::Kind::kRadio);
  EXPECT_EQ(p.uri->dongle, 0);
  EXPECT_EQ(p.uri->channel, 80);
  EXPECT_EQ(p.uri->rate, DataRate::k2M);
  EXPECT_EQ(p.uri->address, 0xE7E7E7E7E7u);
  EXPECT_TRUE(p.uri->safelink);
  EXPECT_EQ(p.uri->text(), "radio://0/80/2M/E7E7E7E7E7");

  p = parse_link_uri("radio://*/2/250K/E7?safelink=0&autoping=0");
  ASSERT_TRUE(p.uri) << p.error;
  EXPECT_EQ(p.uri->dongle, -1);
  EXPECT_EQ(p.uri->rate, DataRate::k250K);
  EXPECT_EQ(p.uri->address, 0xE7u);  // short addresses are zero-padded
  EXPECT_FALSE(p.uri->safelink);
  EXPECT_FALSE(p.uri->autoping);
  EXPECT_EQ(p.uri->text(), "radio://*/2/250K/00000000E7?safelink=0&autoping=0");

  p = parse_link_uri("radio://1");
  ASSERT_TRUE(p.uri) << p.error;
  EXPECT_EQ(p.uri->dongle, 1);
  EXPECT_EQ(p.uri->channel, 80);
}

TEST(LinkUri, UdpUris) {
  auto p = parse_link_uri("udp://127.0.0.1:19850");
  ASSERT_TRUE(p.uri) << p.error;
  EXPECT_EQ(p.uri->kind, LinkUri::Kind::kUdp);
  EXPECT_EQ(p.uri->host, "127.0.0.1");
  EXPECT_EQ(p.uri->port, 19850);
  p = parse_link_uri("udp://localhost:19851");
  ASSERT_TRUE(p.uri) << p.error;
  EXPECT_EQ(p.uri->text(), "udp://127.0.0.1:19851");
}

TEST(LinkUri, BadUrisSayWhatIsWrong) {
  const std::pair<const char*, const char*> cases[] = {
      {"radio://0/200/2M/E7E7E7E7E7", "channel '200' is not 0-125"},
      {"radio://0/80/3M/E7E7E7E7E7", "data rate '3M'"},
      {"radio://0/80/2M/E7E7E7E7E7E7", "up to 10 hex digits"},
      {"radio://0/80/2M/XYZ", "up to 10 hex digits"},
      {"radio://x/80", "dongle 'x'"},
      {"radio://0/80/2M/E7?safelink=2", "expected safelink=0 or =1"},
      {"radio://0/80/2M/E7?fast=1", "unknown option 'fast'"},
      {"radio://", "expected radio://"},
      {"udp://127.0.0.1", "expected udp://<host>:<port>"},
      {"udp://127.0.0.1:0", "port '0' is not 1-65535"},
      {"udp://127.0.0.1:70000", "port '70000'"},
      {"udp://my.host:19850", "host 'my.host'"},
      {"usb://0", "unknown scheme"},
      {"", "unknown scheme"},
  };
  for (const auto& [text, why] : cases) {
    const auto p = parse_link_uri(text);
    EXPECT_FALSE(p.uri) << text;
    EXPECT_NE(p.error.find(why), std::string::npos) << text << " -> " << p.error;
    EXPECT_NE(p.error.find(std::string("'") + text + "'"), std::string::npos) << p.error;
  }
}

/// A UDP socket on 127.0.0.1 playing the drone.
class FakeDroneSocket {
 public:
  FakeDroneSocket() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    timeval tv{1, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~FakeDroneSocket() { ::close(fd_); }
  [[nodiscard]] std::uint16_t port() const { return port_; }
  std::vector<std::uint8_t> receive() {
    std::array<std::uint8_t, 64> buf{};
    socklen_t len = sizeof peer_;
    const ssize_t n =
        ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&peer_), &len);
    return n < 0 ? std::vector<std::uint8_t>{}
                 : std::vector<std::uint8_t>(buf.begin(), buf.begin() + n);
  }
  void reply(const std::vector<std::uint8_t>& bytes) {
    ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&peer_), sizeof peer_);
  }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
  sockaddr_in peer_{};
};

TEST(UdpLink, OneDatagramPerPacketBothWays) {
  FakeDroneSocket drone;
  auto link = open_link("udp://127.0.0.1:" + std::to_string(drone.port()), nullptr);
  link->send(protocol::hover_setpoint(0.2f, 0.0f, 30.0f, 0.5f, protocol::FirmwareProtocol{12}));
  const auto got = drone.receive();
  const std::vector<std::uint8_t> expected{0x70, 0x0a, 0xcd, 0xcc, 0x4c, 0x3e, 0x00, 0x00, 0x00,
                                           0x00, 0x00, 0x00, 0xf0, 0x41, 0x00, 0x00, 0x00, 0x3f};
  EXPECT_EQ(got, expected);
  drone.reply({0xF3});                                 // a null packet: dropped
  drone.reply({});                                     // empty: bad
  drone.reply(std::vector<std::uint8_t>(40, 0x50));    // oversized: bad, not cropped
  drone.reply({protocol::crtp_header(13, 1), 0, 12});  // protocol version 12
  const auto p = link->receive(1000ms);
  ASSERT_TRUE(p);
  EXPECT_EQ(protocol::parse_protocol_version(*p), 12);
  EXPECT_EQ(link->counters().null_received, 1u);
  EXPECT_EQ(link->counters().bad_packets, 2u);
  EXPECT_EQ(link->counters().packets_sent, 1u);
  EXPECT_TRUE(link->last_heard());
  EXPECT_FALSE(link->receive(10ms));
}

TEST(UdpLink, NobodyListeningIsCountedNotFatal) {
  std::uint16_t port = 0;
  {
    FakeDroneSocket gone;
    port = gone.port();
  }
  auto link = open_link("udp://127.0.0.1:" + std::to_string(port), nullptr);
  link->send(protocol::protocol_version_request());
  EXPECT_FALSE(link->receive(50ms));
  link->send(protocol::protocol_version_request());
  const LinkCounters c = link->counters();
  EXPECT_GT(c.send_errors, 0u) << "the bounced datagram (ECONNREFUSED) is counted";
  EXPECT_FALSE(link->last_heard());
}

}  // namespace
}  // namespace tofpilot::bridge
