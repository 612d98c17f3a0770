// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/sweep_shard.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include <nlohmann/json.hpp>

namespace tofpilot::sim::cli {
namespace {

constexpr std::string_view kFormat = "tofpilot.sim.sweep-shard";
constexpr int kVersion = 1;

using Json = nlohmann::json;

[[noreturn]] void fail(const std::string& where, const std::string& problem) {
  throw SweepShardError(where + ": " + problem);
}

const Json& field(const Json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) fail(where + key, "missing");
  return *it;
}

std::int64_t integer(const Json& object, const char* key, const std::string& where,
                     std::int64_t low, std::int64_t high) {
  const Json& v = field(object, key, where);
  if (!v.is_number_integer()) fail(where + key, "must be an integer");
  const std::int64_t n = v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t{INT64_MAX}
                             ? high + 1
                             : v.get<std::int64_t>();
  if (n < low || n > high) {
    fail(where + key, "must be between " + std::to_string(low) + " and " + std::to_string(high));
  }
  return n;
}

double number(const Json& object, const char* key, const std::string& where, double low,
              double high) {
  const Json& v = field(object, key, where);
  if (!v.is_number()) fail(where + key, "must be a number");
  const double x = v.get<double>();
  if (!(x >= low && x <= high)) fail(where + key, "out of range");
  return x;
}

bool boolean(const Json& object, const char* key, const std::string& where) {
  const Json& v = field(object, key, where);
  if (!v.is_boolean()) fail(where + key, "must be true or false");
  return v.get<bool>();
}

std::string text(const Json& object, const char* key, const std::string& where) {
  const Json& v = field(object, key, where);
  if (!v.is_string()) fail(where + key, "must be a string");
  return v.get<std::string>();
}

SweepFlight parse_flight(const Json& f, const std::string& where, const SweepOptions& o) {
  if (!f.is_object()) fail(where, "must be an object");
  SweepFlight out;
  out.speed_index = static_cast<int>(
      integer(f, "speed_index", where, 0, static_cast<std::int64_t>(o.vmax_mps.size()) - 1));
  out.flight = static_cast<int>(integer(f, "flight", where, 0, o.flights - 1));
  out.crashed = boolean(f, "crashed", where);
  out.crash_label = text(f, "crash", where);
  if (out.crashed == out.crash_label.empty()) {
    fail(where + "crash",
         out.crashed ? "empty for a crashed flight" : "set for a crash-free flight");
  }
  constexpr double kMax = 1e9;
  out.flight_time_s = number(f, "flight_time_s", where, 0.0, kMax);
  out.distance_m = number(f, "distance_m", where, 0.0, kMax);
  return out;
}

// What must be equal in every shard of one sweep, as a JSON value to compare.
Json sweep_identity(const SweepShard& s) {
  return {{"world", s.world},
          {"vmax_mps", s.options.vmax_mps},
          {"flights", s.options.flights},
          {"seed", s.options.base_seed},
          {"duration_s", s.options.duration_s ? Json(*s.options.duration_s) : Json(nullptr)},
          {"ideal_sensor", !s.options.realistic_sensor},
          {"policy", avoid::to_string(s.options.policy)},
          {"shard_count", s.options.shard_count}};
}

}  // namespace

std::string sweep_shard_json(const SweepShard& s) {
  Json flights = Json::array();
  for (const SweepFlight& f : s.flights) {
    flights.push_back({{"speed_index", f.speed_index},
                       {"flight", f.flight},
                       {"crashed", f.crashed},
                       {"crash", f.crash_label},
                       {"flight_time_s", f.flight_time_s},
                       {"distance_m", f.distance_m}});
  }
  const Json doc = {
      {"format", kFormat},
      {"version", kVersion},
      {"world", s.world},
      {"vmax_mps", s.options.vmax_mps},
      {"flights", s.options.flights},
      {"seed", s.options.base_seed},
      {"duration_s", s.options.duration_s ? Json(*s.options.duration_s) : Json(nullptr)},
      {"ideal_sensor", !s.options.realistic_sensor},
      {"policy", avoid::to_string(s.options.policy)},
      {"shard", {{"index", s.options.shard_index + 1}, {"count", s.options.shard_count}}},
      {"results", flights}};
  return doc.dump(1) + "\n";
}

SweepShard parse_sweep_shard(std::string_view input) {
  const Json doc = Json::parse(input.begin(), input.end(), nullptr, false);
  if (doc.is_discarded()) fail("document", "not JSON");
  if (!doc.is_object()) fail("document", "not a JSON object");
  if (text(doc, "format", "") != kFormat) {
    fail("format", "not a sweep shard (expected \"" + std::string(kFormat) + "\")");
  }
  if (integer(doc, "version", "", 0, INT32_MAX) != kVersion) {
    fail("version", "this build reads version " + std::to_string(kVersion));
  }
  SweepShard s;
  s.world = text(doc, "world", "");
  const Json& speeds = field(doc, "vmax_mps", "");
  if (!speeds.is_array() || speeds.empty() || speeds.size() > 1000) {
    fail("vmax_mps", "must be a list of 1 to 1000 speeds");
  }
  s.options.vmax_mps.clear();
  for (const Json& v : speeds) {
    if (!v.is_number() || !(v.get<double>() >= 0.05 && v.get<double>() <= 5.0)) {
      fail("vmax_mps", "every speed must be a number between 0.05 and 5 m/s");
    }
    s.options.vmax_mps.push_back(v.get<double>());
  }
  s.options.flights = static_cast<int>(integer(doc, "flights", "", 1, 100000));
  const Json& seed = field(doc, "seed", "");
  if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<std::int64_t>() >= 0)) {
    fail("seed", "must be an integer >= 0");
  }
  s.options.base_seed = seed.get<std::uint64_t>();
  const Json& duration = field(doc, "duration_s", "");
  if (!duration.is_null()) s.options.duration_s = number(doc, "duration_s", "", 1.0, 86400.0);
  s.options.realistic_sensor = !boolean(doc, "ideal_sensor", "");
  // Added after version 1's first files: a shard without it was flown by the paper policy.
  if (doc.contains("policy")) {
    const Json& policy = doc.at("policy");
    if (!policy.is_string() || !avoid::parse_policy(policy.get<std::string>(), &s.options.policy)) {
      fail("policy", "must be \"paper\" or \"tofpilot\"");
    }
  }
  const Json& shard = field(doc, "shard", "");
  if (!shard.is_object()) fail("shard", "must be an object {index, count}");
  s.options.shard_count = static_cast<int>(integer(shard, "count", "shard.", 1, 100000));
  s.options.shard_index =
      static_cast<int>(integer(shard, "index", "shard.", 1, s.options.shard_count)) - 1;
  const Json& results = field(doc, "results", "");
  if (!results.is_array()) fail("results", "must be a list");
  for (std::size_t i = 0; i < results.size(); ++i) {
    const std::string where = "results[" + std::to_string(i) + "].";
    s.flights.push_back(parse_flight(results[i], where, s.options));
    const SweepFlight& f = s.flights.back();
    const int j = f.speed_index * s.options.flights + f.flight;
    if (j % s.options.shard_count != s.options.shard_index) {
      fail(where + "flight", "belongs to shard " + std::to_string(j % s.options.shard_count + 1) +
                                 ", not to this one");
    }
  }
  return s;
}

MergedSweep merge_sweep_shards(const std::vector<SweepShard>& shards,
                               const std::vector<std::string>& names) {
  if (shards.empty()) throw SweepShardError("no shard files given");
  const Json identity = sweep_identity(shards.front());
  const int count = shards.front().options.shard_count;
  std::vector<int> seen(static_cast<std::size_t>(count), -1);
  std::vector<SweepFlight> flights;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const SweepShard& s = shards[i];
    const Json mine = sweep_identity(s);
    for (const auto& [key, value] : identity.items()) {
      if (mine[key] != value) {
        throw SweepShardError(names[i] + ": " + key + " is " + mine[key].dump() + " but " +
                              names.front() + " has " + value.dump() +
                              ": not a shard of the same sweep");
      }
    }
    int& first = seen[static_cast<std::size_t>(s.options.shard_index)];
    if (first >= 0) {
      throw SweepShardError(names[i] + ": shard " + std::to_string(s.options.shard_index + 1) +
                            "/" + std::to_string(count) + " again (also " +
                            names[static_cast<std::size_t>(first)] + ")");
    }
    first = static_cast<int>(i);
    flights.insert(flights.end(), s.flights.begin(), s.flights.end());
  }
  for (std::size_t k = 0; k < seen.size(); ++k) {
    if (seen[k] < 0) {
      throw SweepShardError("shard " + std::to_string(k + 1) + "/" + std::to_string(count) +
                            " is missing (" + std::to_string(shards.size()) + " of " +
                            std::to_string(count) + " given)");
    }
  }
  MergedSweep merged;
  merged.world = shards.front().world;
  merged.options = shards.front().options;
  merged.options.shard_index = 0;
  merged.options.shard_count = 1;
  try {
    merged.rows = summarise_sweep(merged.options, flights);
  } catch (const std::invalid_argument& e) {
    throw SweepShardError(std::string("the shards together: ") + e.what());
  }
  return merged;
}

}  // namespace tofpilot::sim::cli
