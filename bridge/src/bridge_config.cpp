// SPDX-License-Identifier: Apache-2.0
// crazyflies.yaml: defaults for all, per type, per drone (docs/bridge.md).
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "tofpilot/bridge/drone_bridge.hpp"

namespace tofpilot::bridge {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& why) {
  throw BridgeConfigError(where + ": " + why);
}

double number(const YAML::Node& n, const std::string& where, double lo, double hi) {
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(where, "expected a number");
  }
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream s;
    s << "must be between " << lo << " and " << hi << " (got " << v << ")";
    fail(where, s.str());
  }
  return v;
}

/// Applies the settings keys of `node` onto `s`; other keys are left to the caller.
void apply_settings(const YAML::Node& node, const std::string& where, DroneSettings* s,
                    const std::set<std::string>& other_keys) {
  if (!node.IsMap()) fail(where, "expected a mapping");
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    const std::string at = where + "." + key;
    const YAML::Node& v = kv.second;
    if (key == "setpoint_hz") {
      s->setpoint_hz = number(v, at, 10.0, 100.0);
    } else if (key == "hold_after_s") {
      s->hold_after_s = number(v, at, 0.0, 0.45);  // inside the drone's 0.5 s watchdog
    } else if (key == "land_after_s") {
      s->land_after_s = number(v, at, 0.0, 3600.0);
    } else if (key == "unreachable_after_s") {
      s->unreachable_after_s = number(v, at, 0.2, 60.0);
    } else if (key == "reconnect_every_s") {
      s->reconnect_every_s = number(v, at, 0.1, 60.0);
    } else if (key == "takeoff_duration_s") {
      s->takeoff_duration_s = number(v, at, 0.5, 30.0);
    } else if (key == "land_duration_s") {
      s->land_duration_s = number(v, at, 0.5, 30.0);
    } else if (key == "state_period_ms") {
      s->state_period_ms = static_cast<std::uint16_t>(number(v, at, 5.0, 1000.0));
    } else if (key == "positioning") {
      const std::string p = v.IsScalar() ? v.Scalar() : "";
      if (p != "auto" && p != "world" && p != "odometry") {
        fail(at, "expected auto, world or odometry (got '" + p + "')");
      }
      s->positioning = p;
    } else if (other_keys.count(key) == 0) {
      fail(at,
           "unknown key (settings: setpoint_hz, hold_after_s, land_after_s, "
           "unreachable_after_s, reconnect_every_s, takeoff_duration_s, land_duration_s, "
           "state_period_ms, positioning)");
    }
  }
  if (s->land_after_s > 0.0 && s->hold_after_s > 0.0 && s->land_after_s <= s->hold_after_s) {
    fail(where, "land_after_s must be longer than hold_after_s (or 0)");
  }
}

}  // namespace

BridgeConfig parse_bridge_config(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(source, std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) fail(source, "expected a mapping with 'drones:'");
  DroneSettings defaults;
  std::map<std::string, DroneSettings> types;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key != "defaults" && key != "types" && key != "drones") {
      fail(source + ": " + key, "unknown key (known: defaults, types, drones)");
    }
  }
  if (root["defaults"]) apply_settings(root["defaults"], source + ": defaults", &defaults, {});
  if (root["types"]) {
    if (!root["types"].IsMap()) fail(source + ": types", "expected a mapping of type names");
    for (const auto& kv : root["types"]) {
      DroneSettings s = defaults;
      const std::string name = kv.first.as<std::string>();
      apply_settings(kv.second, source + ": types." + name, &s, {});
      types[name] = s;
    }
  }
  const YAML::Node drones = root["drones"];
  if (!drones || !drones.IsSequence() || drones.size() == 0) {
    fail(source + ": drones", "expected a list with at least one drone");
  }
  BridgeConfig config;
  std::set<std::uint16_t> ids;
  std::set<std::string> uris;
  for (std::size_t i = 0; i < drones.size(); ++i) {
    const std::string where = source + ": drones[" + std::to_string(i) + "]";
    const YAML::Node d = drones[i];
    if (!d.IsMap()) fail(where, "expected a mapping with id and uri");
    DroneEntry e;
    if (!d["id"]) fail(where, "missing 'id'");
    e.id = static_cast<std::uint16_t>(number(d["id"], where + ".id", 0, 65535));
    if (!ids.insert(e.id).second) fail(where + ".id", "drone " + std::to_string(e.id) + " twice");
    if (!d["uri"]) fail(where, "missing 'uri'");
    e.uri = d["uri"].as<std::string>();
    const LinkUriParse p = parse_link_uri(e.uri);
    if (!p.uri) fail(where + ".uri", p.error);
    e.uri = p.uri->text();
    if (!uris.insert(e.uri).second) fail(where + ".uri", e.uri + " is used by two drones");
    e.settings = defaults;
    if (d["type"]) {
      e.type = d["type"].as<std::string>();
      const auto t = types.find(e.type);
      if (t == types.end()) fail(where + ".type", "unknown type '" + e.type + "' (not in types:)");
      e.settings = t->second;
    }
    if (d["pose"]) {
      const YAML::Node pose = d["pose"];
      if (!pose.IsSequence() || pose.size() != 3) {
        fail(where + ".pose", "expected [x_m, y_m, yaw_deg]");
      }
      e.x_m = number(pose[0], where + ".pose[0]", -1e4, 1e4);
      e.y_m = number(pose[1], where + ".pose[1]", -1e4, 1e4);
      e.yaw_deg = number(pose[2], where + ".pose[2]", -360, 360);
    }
    apply_settings(d, where, &e.settings, {"id", "uri", "type", "pose"});
    config.drones.push_back(e);
  }
  return config;
}

BridgeConfig load_bridge_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw BridgeConfigError(path + ": cannot open the bridge config");
  std::stringstream s;
  s << in.rdbuf();
  return parse_bridge_config(s.str(), path);
}

}  // namespace tofpilot::bridge
