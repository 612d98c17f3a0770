// SPDX-License-Identifier: Apache-2.0
#include "avoid_replay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "tofpilot/ground/recording.hpp"
#include "tofpilot/idl/cdr.hpp"

namespace tofpilot::ground::cli {
namespace {

constexpr double kFloatTolerance = 1e-5;
constexpr double kFasterMps = 1e-3;  // below this, the same speed

struct NearestZone {
  std::int32_t mm = std::numeric_limits<std::int32_t>::max();
  std::uint8_t row = 0;
  std::uint8_t col = 0;
  double height_m = 0;  // of the drone, from the last state before the frame
};

NearestZone nearest_valid_zone(const idl::DepthFrame& f) {
  const onboard::DepthFrame core = avoid::to_core_frame(f);
  NearestZone n;
  const std::size_t width = core.width();
  for (std::size_t i = 0; i < core.zone_count(); ++i) {
    if (onboard::zone_valid(core, i) && core.distance_mm[i] >= 0 && core.distance_mm[i] < n.mm) {
      n = {core.distance_mm[i], static_cast<std::uint8_t>(i / width),
           static_cast<std::uint8_t>(i % width)};
    }
  }
  return n;
}

void compare(const idl::AvoidanceDecision& rec, const idl::AvoidanceDecision& ours, bool golden,
             std::vector<FieldDiff>* out) {
  const auto num = [&](const char* name, double a, double b, bool is_float) {
    const bool same = is_float ? std::abs(a - b) <= kFloatTolerance : a == b;
    if (!same) out->push_back({name, a, b});
  };
#define TOFPILOT_INT(f) num(#f, static_cast<double>(rec.f), static_cast<double>(ours.f), false)
#define TOFPILOT_FLT(f) num(#f, static_cast<double>(rec.f), static_cast<double>(ours.f), true)
  TOFPILOT_INT(group_count);
  TOFPILOT_INT(has_target);
  if (rec.has_target && ours.has_target) {
    TOFPILOT_INT(target_pixels);
    TOFPILOT_INT(target_top_row);
    TOFPILOT_INT(target_bottom_row);
    TOFPILOT_INT(target_left_col);
    TOFPILOT_INT(target_right_col);
    TOFPILOT_INT(target_min_distance_mm);
    TOFPILOT_FLT(target_mean_row);
    TOFPILOT_FLT(target_mean_col);
  }
  if (!golden) {
    TOFPILOT_INT(branch);
    TOFPILOT_INT(dead_end);
    TOFPILOT_FLT(sp_vy_mps);
  }
  TOFPILOT_FLT(cmd_vx);
  TOFPILOT_FLT(cmd_vz);
  TOFPILOT_FLT(cmd_turn_raw);
  TOFPILOT_FLT(cmd_turn_out);
  TOFPILOT_FLT(sp_vx_mps);
  TOFPILOT_FLT(sp_z_m);
  TOFPILOT_FLT(sp_yaw_rate_dps);
#undef TOFPILOT_INT
#undef TOFPILOT_FLT
}

}  // namespace

IntoAvoidReport replay_into_avoid(const mcap::File& file, const IntoAvoidOptions& o) {
  IntoAvoidReport r;
  std::map<std::uint16_t, idl::MessageKind> kinds;
  std::map<std::uint16_t, std::string> topics;
  bool has_depth = false;
  for (const auto& [id, ch] : file.channels) {
    if (const auto k = kind_of_channel(file, ch)) {
      kinds[id] = *k;
      topics[id] = ch.topic;
      has_depth = has_depth || ch.topic == "tofpilot/depth";
    }
  }
  if (!has_depth) throw RecordingError("the file has no tofpilot/depth channel to replay");
  if (const auto it = file.metadata.find("tofpilot.golden"); it != file.metadata.end()) {
    r.golden = true;
  }
  const auto wanted = [&](std::uint16_t drone) {
    return o.drones.empty() || o.drones.count(drone) != 0;
  };

  avoid::AvoidService service(o.service);
  avoid::AvoidOutput out;
  using Key = std::pair<std::uint16_t, std::uint32_t>;  // drone, frame seq
  std::map<Key, idl::AvoidanceDecision> recorded;
  std::map<Key, idl::AvoidanceDecision> ours;
  std::map<Key, NearestZone> nearest;
  std::map<std::uint16_t, double> height_m;
  for (const mcap::Message* m : file.by_log_time()) {
    const auto k = kinds.find(m->channel_id);
    if (k == kinds.end()) continue;
    const std::string& topic = topics[m->channel_id];
    out.clear();
    if (topic == "tofpilot/depth") {
      idl::DepthFrame f;
      if (!idl::cdr::decode(m->data, &f).ok()) {
        ++r.undecodable;
        continue;
      }
      if (!wanted(f.drone_id)) continue;
      ++r.frames;
      NearestZone& n = nearest[{f.drone_id, f.seq}];
      n = nearest_valid_zone(f);
      n.height_m = height_m[f.drone_id];
      service.on_depth(f, &out);
    } else if (topic == "tofpilot/state") {
      idl::DroneState s;
      if (!idl::cdr::decode(m->data, &s).ok()) {
        ++r.undecodable;
        continue;
      }
      height_m[s.drone_id] = static_cast<double>(s.position_m[2]);
      if (wanted(s.drone_id)) {
        service.on_state(s, &out);
      } else {
        service.observe_state(s);
      }
    } else if (topic == "tofpilot/command") {
      // The ground's take-off, land and stop; what an avoidance participant sent is the output.
      idl::Command c;
      if (!idl::cdr::decode(m->data, &c).ok()) {
        ++r.undecodable;
        continue;
      }
      if (c.source_id == o.service.source_id || !wanted(c.drone_id)) continue;
      service.on_command(c, &out);
    } else if (topic == "tofpilot/decision") {
      idl::AvoidanceDecision d;
      if (!idl::cdr::decode(m->data, &d).ok()) {
        ++r.undecodable;
        continue;
      }
      if (!wanted(d.drone_id)) continue;
      recorded[{d.drone_id, d.frame_seq}] = d;
    }
    for (const idl::AvoidanceDecision& d : out.decisions) ours[{d.drone_id, d.frame_seq}] = d;
  }
  r.recorded_decisions = recorded.size();
  r.our_decisions = ours.size();
  const auto list = [&](FrameDiff diff) {
    ++r.differing;
    for (const FieldDiff& f : diff.fields) ++r.field_counts[f.field];
    if (diff.fields.empty()) ++r.field_counts[diff.what];
    if (r.listed.size() < o.max_listed) r.listed.push_back(std::move(diff));
  };
  for (const auto& [key, rec] : recorded) {
    const auto it = ours.find(key);
    if (it == ours.end()) {
      list({key.first, key.second, rec.stamp_ns, {}, "no decision of ours for this frame"});
      continue;
    }
    ++r.compared;
    const auto near = nearest.find(key);
    if (near != nearest.end() && near->second.mm < kNearMm) {
      ++r.near_frames;
      // Forward, and faster forward than the recorded decision (backing off less hard is
      // not it).
      const auto ours_vx = static_cast<double>(it->second.sp_vx_mps);
      if (ours_vx > kFasterMps && ours_vx > static_cast<double>(rec.sp_vx_mps) + kFasterMps) {
        ++r.faster_near;
        if (r.faster_near_listed.size() < o.max_listed) {
          r.faster_near_listed.push_back(
              {key.first, key.second, rec.stamp_ns, near->second.mm, near->second.row,
               near->second.col, it->second.target_min_distance_mm, near->second.height_m,
               static_cast<double>(rec.sp_vx_mps), static_cast<double>(it->second.sp_vx_mps)});
        }
      }
    }
    FrameDiff diff{key.first, key.second, rec.stamp_ns, {}, "differs"};
    compare(rec, it->second, r.golden, &diff.fields);
    if (diff.fields.empty()) {
      ++r.matching;
    } else {
      list(std::move(diff));
    }
  }
  for (const auto& [key, d] : ours) {
    if (recorded.count(key) == 0 && !recorded.empty()) {
      list({key.first, key.second, d.stamp_ns, {}, "decided by us, not in the recording"});
    }
  }
  return r;
}

}  // namespace tofpilot::ground::cli
