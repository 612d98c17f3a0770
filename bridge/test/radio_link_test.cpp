// SPDX-License-Identifier: Apache-2.0
// The Crazyradio link's protocol against a fake USB dongle and fake Crazyflies: vendor
// requests, safelink under loss (no duplicates up, no loss down), polling, several drones on
// one dongle, absent drones, a missing or wrong dongle.
#include <thread>

#include <gtest/gtest.h>

#include "fake_crazyradio.hpp"

#include "tofpilot/bridge/crazyradio.hpp"

namespace tofpilot::bridge {
namespace {

using namespace std::chrono_literals;
using testing::Bytes;
using testing::FakeAir;
using testing::FakeNrf51;
using testing::FakeUsbBus;
using testing::VendorRequest;

LinkUri uri(std::string_view text) {
  const LinkUriParse p = parse_link_uri(text);
  EXPECT_TRUE(p.uri) << p.error;
  return *p.uri;
}

protocol::CrtpPacket numbered(std::uint8_t n) {
  const std::array<std::uint8_t, 2> body{n, static_cast<std::uint8_t>(~n)};
  return *protocol::make_packet(protocol::CrtpPort::kLog, 1, body);
}

Bytes downlink_packet(std::uint8_t n) { return {protocol::crtp_header(5, 2), n, 0xAB}; }

struct Rig {
  FakeAir air;
  FakeNrf51 drone;
  std::vector<VendorRequest> requests;
  RadioPool pool{std::make_unique<FakeUsbBus>(&air, 1, &requests)};
  explicit Rig(std::uint64_t address = 0xE7E7E7E7E7, std::uint8_t channel = 80) {
    air.drones[{channel, 2, address}] = &drone;
  }
};

TEST(RadioLink, TunesTheDongleOnceAndSendsTheAddressMostSignificantByteFirst) {
  Rig rig(0x0102030405);
  auto link = rig.pool.open(uri("radio://0/80/2M/0102030405?safelink=0"));
  link->send(numbered(1));
  link->send(numbered(2));
  int channel = 0, rate = 0, address = 0;
  for (const VendorRequest& r : rig.requests) {
    if (r.request == Crazyradio::kSetChannel) {
      ++channel;
      EXPECT_EQ(r.value, 80);
    }
    if (r.request == Crazyradio::kSetDataRate) {
      ++rate;
      EXPECT_EQ(r.value, 2);
    }
    if (r.request == Crazyradio::kSetAddress) {
      ++address;
      EXPECT_EQ(r.data, (Bytes{0x01, 0x02, 0x03, 0x04, 0x05}));
    }
  }
  EXPECT_EQ(channel, 1);
  EXPECT_EQ(rate, 1);
  EXPECT_EQ(address, 1);
  ASSERT_EQ(rig.drone.accepted.size(), 2u);
  EXPECT_EQ(rig.drone.accepted[0], (Bytes{protocol::crtp_header(5, 1), 1, 0xFE}));
}

TEST(RadioLink, SafelinkDeliversEveryUplinkPacketOnceInOrderDespiteLostAcks) {
  Rig rig;
  // Every third ack is lost: the firmware got the packet, the host resends it.
  rig.drone.lose_ack = [](std::uint64_t n) { return n % 3 == 2; };
  auto link = rig.pool.open(uri("radio://0/80/2M/E7E7E7E7E7"));
  auto* radio = dynamic_cast<RadioLink*>(link.get());
  ASSERT_NE(radio, nullptr);
  ASSERT_TRUE(radio->safelink_active());
  for (std::uint8_t i = 0; i < 30; ++i) link->send(numbered(i));
  ASSERT_EQ(rig.drone.accepted.size(), 30u);
  for (std::uint8_t i = 0; i < 30; ++i) {
    EXPECT_EQ(rig.drone.accepted[i][1], i) << "packet " << int{i};
  }
  EXPECT_GT(rig.drone.duplicates_dropped, 0u) << "the loss pattern never made a resend";
  EXPECT_GT(link->counters().acks_lost, 0u);
  EXPECT_EQ(link->counters().packets_sent, 30u);
}

TEST(RadioLink, SafelinkLosesNoDownlinkPacketAndDuplicatesNone) {
  Rig rig;
  rig.drone.lose_ack = [](std::uint64_t n) { return n % 4 == 1; };
  auto link = rig.pool.open(uri("radio://0/80/2M/E7E7E7E7E7"));
  for (std::uint8_t i = 0; i < 40; ++i) rig.drone.downlink.push_back(downlink_packet(i));
  std::vector<std::uint8_t> got;
  while (got.size() < 40) {
    const auto p = link->receive(200ms);
    ASSERT_TRUE(p) << "after " << got.size() << " packets";
    got.push_back(p->payload[0]);
  }
  for (std::uint8_t i = 0; i < 40; ++i) EXPECT_EQ(got[i], i);
  EXPECT_FALSE(link->receive(20ms)) << "a packet arrived twice";
  EXPECT_GT(link->counters().null_received, 0u) << "idle acks are counted, not passed up";
}

TEST(RadioLink, WithoutSafelinkNothingIsResentAndTheHandshakeIsNeverSent) {
  Rig rig;
  rig.drone.lose_uplink = [](std::uint64_t n) { return n % 2 == 1; };
  auto link = rig.pool.open(uri("radio://0/80/2M/E7E7E7E7E7?safelink=0"));
  for (std::uint8_t i = 0; i < 10; ++i) link->send(numbered(i));
  EXPECT_FALSE(rig.drone.safelink);
  EXPECT_EQ(rig.drone.accepted.size(), 5u);
  EXPECT_EQ(link->counters().acks_lost, 5u);
  EXPECT_EQ(link->counters().packets_sent, 5u);
}

TEST(RadioLink, PollsForDownlinkWhenIdleAndDropsIdleAcks) {
  Rig rig;
  auto link = rig.pool.open(uri("radio://0/80/2M/E7E7E7E7E7"));
  EXPECT_FALSE(link->receive(10ms));
  const std::uint64_t polls = rig.drone.exchanges;
  EXPECT_GT(polls, 1u) << "receive() must poll with null packets";
  rig.drone.downlink.push_back(downlink_packet(7));
  const auto p = link->receive(100ms);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->port, 5);
  EXPECT_EQ(p->channel, 2);
  EXPECT_EQ(p->payload[0], 7);
  EXPECT_TRUE(link->last_heard());
}

TEST(RadioLink, WithAutopingOffReceiveOnlyReturnsWhatAcksBrought) {
  Rig rig;
  auto link = rig.pool.open(uri("radio://0/80/2M/E7E7E7E7E7?safelink=0&autoping=0"));
  rig.drone.downlink.push_back(downlink_packet(1));
  const std::uint64_t before = rig.drone.exchanges;
  EXPECT_FALSE(link->receive(10ms));
  EXPECT_EQ(rig.drone.exchanges, before);
  link->send(numbered(9));
  const auto p = link->receive(10ms);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->payload[0], 1);
}

TEST(RadioLink, AnAbsentDroneIsCountedNotFatal) {
  Rig rig;
  auto link = rig.pool.open(uri("radio://0/80/2M/E7E7E7E7E8"));  // nobody has this address
  auto* radio = dynamic_cast<RadioLink*>(link.get());
  EXPECT_FALSE(radio->safelink_active());
  link->send(numbered(1));
  EXPECT_FALSE(link->receive(5ms));
  EXPECT_GT(link->counters().acks_lost, 0u);
  EXPECT_EQ(link->counters().packets_sent, 0u);
  EXPECT_FALSE(link->last_heard());
  // It switches on later: safelink is retried and packets get through.
  rig.air.drones[{80, 2, 0xE7E7E7E7E8}] = &rig.drone;
  std::this_thread::sleep_for(210ms);
  link->send(numbered(2));
  EXPECT_TRUE(radio->safelink_active());
  ASSERT_EQ(rig.drone.accepted.size(), 1u);
  EXPECT_EQ(rig.drone.accepted[0][1], 2);
}

TEST(RadioLink, AnOversizedAckPayloadIsCountedAndDropped) {
  Rig rig;
  auto link = rig.pool.open(uri("radio://0/80/2M/E7E7E7E7E7?safelink=0"));
  rig.drone.downlink.push_back(Bytes(32, 0x50));  // 32 bytes: one more than CRTP allows
  rig.drone.downlink.push_back(downlink_packet(3));
  const auto p = link->receive(100ms);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->payload[0], 3);
  EXPECT_EQ(link->counters().bad_packets, 1u);
}

TEST(RadioLink, TwoDronesShareOneDongleFromTwoThreads) {
  FakeAir air;
  FakeNrf51 a, b;
  air.drones[{80, 2, 0xE7E7E7E701}] = &a;
  air.drones[{80, 2, 0xE7E7E7E702}] = &b;
  auto bus = std::make_unique<FakeUsbBus>(&air, 1);
  FakeUsbBus* bus_view = bus.get();
  RadioPool pool(std::move(bus));
  auto la = pool.open(uri("radio://0/80/2M/E7E7E7E701"));
  auto lb = pool.open(uri("radio://0/80/2M/E7E7E7E702"));
  EXPECT_EQ(bus_view->opened, 1) << "one dongle, opened once";
  for (std::uint8_t i = 0; i < 20; ++i) {
    a.downlink.push_back(downlink_packet(i));
    b.downlink.push_back(downlink_packet(static_cast<std::uint8_t>(100 + i)));
  }
  auto run = [](Link* link, std::uint8_t first, std::vector<std::uint8_t>* got) {
    for (std::uint8_t i = 0; i < 20; ++i)
      link->send(numbered(static_cast<std::uint8_t>(first + i)));
    while (got->size() < 20) {
      const auto p = link->receive(500ms);
      if (!p) return;
      got->push_back(p->payload[0]);
    }
  };
  std::vector<std::uint8_t> got_a, got_b;
  std::thread ta(run, la.get(), 0, &got_a);
  std::thread tb(run, lb.get(), 100, &got_b);
  ta.join();
  tb.join();
  ASSERT_EQ(got_a.size(), 20u);
  ASSERT_EQ(got_b.size(), 20u);
  ASSERT_EQ(a.accepted.size(), 20u);
  ASSERT_EQ(b.accepted.size(), 20u);
  for (std::uint8_t i = 0; i < 20; ++i) {
    EXPECT_EQ(got_a[i], i);
    EXPECT_EQ(got_b[i], 100 + i);
    EXPECT_EQ(a.accepted[i][1], i);
    EXPECT_EQ(b.accepted[i][1], 100 + i);
  }
}

TEST(RadioLink, AnUnpluggedDongleCountsTransferErrors) {
  FakeAir air;
  FakeNrf51 d;
  air.drones[{80, 2, 0xE7E7E7E7E7}] = &d;
  auto device = std::make_unique<testing::FakeCrazyradio>(&air);
  testing::FakeCrazyradio* view = device.get();
  auto radio = std::make_shared<Crazyradio>(std::move(device));
  RadioLink link(radio, uri("radio://0/80/2M/E7E7E7E7E7"));
  view->fail_transfers = true;
  link.send(numbered(1));
  EXPECT_GT(link.counters().send_errors, 0u);
}

TEST(RadioPool, NoDongleOrAWrongIndexIsAClearError) {
  FakeAir air;
  RadioPool none(std::make_unique<FakeUsbBus>(&air, 0));
  try {
    (void)none.open(uri("radio://0/80/2M/E7E7E7E7E7"));
    FAIL() << "no exception";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find("no Crazyradio PA found"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("radio://0/80/2M/E7E7E7E7E7"), std::string::npos);
  }
  RadioPool one(std::make_unique<FakeUsbBus>(&air, 1));
  try {
    (void)one.open(uri("radio://1/80/2M/E7E7E7E7E7"));
    FAIL() << "no exception";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find("1 Crazyradio PA(s) found"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)open_link("radio://0/80/2M/E7E7E7E7E7", nullptr), LinkError);
  EXPECT_THROW((void)open_link("tcp://1.2.3.4:5", &one), LinkError);
}

}  // namespace
}  // namespace tofpilot::bridge
