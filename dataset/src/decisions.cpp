// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/dataset/decisions.hpp"

#include <cstdio>

namespace tofpilot::dataset {
namespace {

void append_float(std::string* s, float v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.6g", static_cast<double>(v));
  s->append(buf, static_cast<std::size_t>(n));
}

void append_int(std::string* s, long long v) { s->append(std::to_string(v)); }

}  // namespace

std::string format_decision_row(std::int64_t ts_ms, std::size_t frame_index,
                                const onboard::FrameDecision& d) {
  std::string s;
  s.reserve(128);
  append_int(&s, ts_ms);
  s += ',';
  append_int(&s, static_cast<long long>(frame_index));
  s += ',';
  append_int(&s, d.features.group_count);
  s += ',';
  if (d.features.has_target) {
    const onboard::ZoneGroup& g = d.features.target;
    append_int(&s, g.min_distance_mm);
    s += ',';
    append_int(&s, g.top_row);
    s += ',';
    append_int(&s, g.bottom_row);
    s += ',';
    append_int(&s, g.left_col);
    s += ',';
    append_int(&s, g.right_col);
    s += ',';
    append_float(&s, g.mean_row);
    s += ',';
    append_float(&s, g.mean_col);
    s += ',';
    append_int(&s, g.pixel_count);
    s += ',';
  } else {
    s += ",,,,,,,,";
  }
  for (const float v : {d.command.vx, d.command.vz, d.command.turn_raw, d.command.turn_out,
                        d.setpoint.vx_mps, d.setpoint.z_m}) {
    append_float(&s, v);
    s += ',';
  }
  append_float(&s, d.setpoint.yaw_rate_dps);
  return s;
}

}  // namespace tofpilot::dataset
