// SPDX-License-Identifier: Apache-2.0
// crazyflies.yaml: precedence (defaults < type < drone), poses, and errors that name the file,
// the entry and the key.
#include <gtest/gtest.h>

#include "tofpilot/bridge/drone_bridge.hpp"

namespace tofpilot::bridge {
namespace {

TEST(BridgeConfig, DefaultsThenTypeThenDrone) {
  const BridgeConfig c = parse_bridge_config(R"(
defaults: {setpoint_hz: 40, land_after_s: 4}
types:
  cf21: {hold_after_s: 0.2}
drones:
  - {id: 1, uri: "radio://0/80/2M/E7E7E7E701", type: cf21, pose: [1.0, -2.0, 90]}
  - {id: 2, uri: "udp://localhost:19851", setpoint_hz: 25, positioning: world}
)",
                                             "test.yaml");
  ASSERT_EQ(c.drones.size(), 2u);
  const DroneEntry& a = c.drones[0];
  EXPECT_EQ(a.id, 1);
  EXPECT_EQ(a.uri, "radio://0/80/2M/E7E7E7E701");
  EXPECT_EQ(a.type, "cf21");
  EXPECT_DOUBLE_EQ(a.settings.setpoint_hz, 40);    // defaults
  EXPECT_DOUBLE_EQ(a.settings.hold_after_s, 0.2);  // type
  EXPECT_DOUBLE_EQ(a.settings.land_after_s, 4);
  EXPECT_DOUBLE_EQ(a.x_m, 1.0);
  EXPECT_DOUBLE_EQ(a.y_m, -2.0);
  EXPECT_DOUBLE_EQ(a.yaw_deg, 90);
  const DroneEntry& b = c.drones[1];
  EXPECT_EQ(b.uri, "udp://127.0.0.1:19851");     // canonical form
  EXPECT_DOUBLE_EQ(b.settings.setpoint_hz, 25);  // the drone's own
  EXPECT_EQ(b.settings.positioning, "world");
  EXPECT_EQ(a.settings.positioning, "auto");       // the default: from the decks
  EXPECT_DOUBLE_EQ(b.settings.hold_after_s, 0.3);  // built-in default
}

TEST(BridgeConfig, ErrorsNameTheFileTheEntryAndTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"drones: []", "cf.yaml: drones: expected a list with at least one drone"},
      {"drone: [{id: 1}]", "cf.yaml: drone: unknown key"},
      {"drones: [{uri: 'udp://127.0.0.1:1'}]", "cf.yaml: drones[0]: missing 'id'"},
      {"drones: [{id: 1}]", "cf.yaml: drones[0]: missing 'uri'"},
      {"drones: [{id: 1, uri: 'radio://0/300'}]",
       "cf.yaml: drones[0].uri: link URI 'radio://0/300': channel '300' is not 0-125"},
      {"drones: [{id: 1, uri: 'udp://127.0.0.1:1'}, {id: 1, uri: 'udp://127.0.0.1:2'}]",
       "cf.yaml: drones[1].id: drone 1 twice"},
      {"drones: [{id: 1, uri: 'udp://127.0.0.1:1'}, {id: 2, uri: 'udp://localhost:1'}]",
       "drones[1].uri: udp://127.0.0.1:1 is used by two drones"},
      {"drones: [{id: 1, uri: 'udp://127.0.0.1:1', type: big}]", "unknown type 'big'"},
      {"drones: [{id: 1, uri: 'udp://127.0.0.1:1', pose: [1, 2]}]", "expected [x_m, y_m, yaw_deg]"},
      {"drones: [{id: 1, uri: 'udp://127.0.0.1:1', hold_after_s: 0.6}]",
       "drones[0].hold_after_s: must be between 0 and 0.45"},
      {"drones: [{id: 1, uri: 'udp://127.0.0.1:1', speed: 3}]", "drones[0].speed: unknown key"},
      {"drones: [{id: 1, uri: 'udp://127.0.0.1:1', positioning: gps}]",
       "drones[0].positioning: expected auto, world or odometry (got 'gps')"},
      {"defaults: {hold_after_s: 0.4, land_after_s: 0.2}\ndrones: [{id: 1, uri: "
       "'udp://127.0.0.1:1'}]",
       "land_after_s must be longer than hold_after_s"},
      {"drones: [{id: x, uri: 'udp://127.0.0.1:1'}]", "drones[0].id: expected a number"},
      {"drones: [", "not valid YAML"},
  };
  for (const auto& [yaml, message] : cases) {
    try {
      (void)parse_bridge_config(yaml, "cf.yaml");
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const BridgeConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos)
          << yaml << "\n -> " << e.what();
    }
  }
  EXPECT_THROW((void)load_bridge_config("/no/such/crazyflies.yaml"), BridgeConfigError);
}

}  // namespace
}  // namespace tofpilot::bridge
