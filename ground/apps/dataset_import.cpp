// SPDX-License-Identifier: Apache-2.0
#include "dataset_import.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "tofpilot/dataset/csv_table.hpp"
#include "tofpilot/dataset/tof_csv.hpp"
#include "tofpilot/dds/participant.hpp"
#include "tofpilot/ground/recording.hpp"
#include "tofpilot/idl/cdr.hpp"
#include "tofpilot/idl/messages.hpp"
#include "tofpilot/world/geometry.hpp"

namespace tofpilot::ground::cli {
namespace {

constexpr std::uint64_t kNsPerMs = 1'000'000;

using dataset::CsvTable;
using dataset::read_csv_table;

struct Out {
  std::uint16_t channel;
  std::uint64_t time_ns;
  std::vector<std::uint8_t> payload;
};

std::uint64_t ms_to_ns(const CsvTable& csv, std::size_t line, double ms) {
  if (ms < 0) csv.fail(line, "negative timestamp");
  return static_cast<std::uint64_t>(std::llround(ms)) * kNsPerMs;
}

void body_velocity(idl::DroneState* s) {
  const double yaw = world::deg_to_rad(static_cast<double>(s->yaw_deg));
  const double vx = s->velocity_mps[0];
  const double vy = s->velocity_mps[1];
  s->body_velocity_mps[0] = static_cast<float>(std::cos(yaw) * vx + std::sin(yaw) * vy);
  s->body_velocity_mps[1] = static_cast<float>(-std::sin(yaw) * vx + std::cos(yaw) * vy);
  s->body_velocity_mps[2] = s->velocity_mps[2];
}

/// A record's name and how its files are named in errors ("O4/state_ToF.csv").
struct Record {
  std::filesystem::path dir;
  std::string name;
  [[nodiscard]] std::string shown(const char* file) const { return name + "/" + file; }
};

std::vector<dataset::TofRecordFrame> read_frames(const Record& rec) {
  std::vector<dataset::TofRecordFrame> frames;
  try {
    frames = dataset::read_tof_csv(rec.dir / "state_ToF.csv");  // names file and line
  } catch (const std::exception& e) {
    throw DatasetError(e.what());
  }
  if (frames.empty()) throw DatasetError(rec.shown("state_ToF.csv") + ": no frames");
  return frames;
}

void add_depth(const std::vector<dataset::TofRecordFrame>& frames, std::uint16_t drone_id,
               std::uint16_t channel, std::vector<Out>* out) {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    idl::DepthFrame f{};
    f.drone_id = drone_id;
    f.sensor = idl::Sensor::kFront;
    f.resolution = 8;
    f.seq = static_cast<std::uint32_t>(i);
    f.drone_stamp_ns = static_cast<std::uint64_t>(frames[i].timestamp_ms) * kNsPerMs;
    for (std::size_t z = 0; z < 64; ++z) {
      f.distance_mm[z] = frames[i].frame.distance_mm[z];
      f.nb_target[z] = frames[i].frame.nb_target[z];
      f.status[z] = frames[i].frame.status[z];
    }
    out->push_back({channel, f.drone_stamp_ns, idl::cdr::encoded(f)});
  }
}

using Attitude = std::vector<std::pair<double, std::array<double, 3>>>;  // (ms, roll pitch yaw)

Attitude attitude_of(const CsvTable& att) {
  const std::size_t a_t = att.column("timeStamp");
  const std::size_t a_r = att.column("stateEstimate.roll");
  const std::size_t a_p = att.column("stateEstimate.pitch");
  const std::size_t a_y = att.column("stateEstimate.yaw");
  Attitude attitude;
  for (const auto& [line, row] : att.rows) {
    attitude.push_back(
        {att.number(line, row, a_t),
         {att.number(line, row, a_r), att.number(line, row, a_p), att.number(line, row, a_y)}});
  }
  return attitude;
}

/// The attitude row nearest `t` by time (rows are 1-3 ms apart; never by row number).
const std::array<double, 3>& nearest_attitude(const Attitude& attitude, double t) {
  const auto it = std::lower_bound(attitude.begin(), attitude.end(), t,
                                   [](const auto& a, double v) { return a.first < v; });
  auto best = it == attitude.end() ? std::prev(it) : it;
  if (it != attitude.begin() && it != attitude.end() &&
      std::abs(std::prev(it)->first - t) < std::abs(it->first - t)) {
    best = std::prev(it);
  }
  return best->second;
}

/// The state estimate: position and velocity (group00) with the nearest attitude (group01).
std::vector<idl::DroneState> read_states(const Record& rec, const DatasetImportOptions& o) {
  const CsvTable pos = read_csv_table(rec.dir / "state_Crazyflie_group00.csv",
                                      rec.shown("state_Crazyflie_group00.csv"));
  const CsvTable att = read_csv_table(rec.dir / "state_Crazyflie_group01.csv",
                                      rec.shown("state_Crazyflie_group01.csv"));
  const std::size_t c_t = pos.column("timeStamp");
  const std::size_t c_p[3] = {pos.column("stateEstimate.x"), pos.column("stateEstimate.y"),
                              pos.column("stateEstimate.z")};
  const std::size_t c_v[3] = {pos.column("stateEstimate.vx"), pos.column("stateEstimate.vy"),
                              pos.column("stateEstimate.vz")};
  const Attitude attitude = attitude_of(att);
  std::vector<idl::DroneState> states;
  for (const auto& [line, row] : pos.rows) {
    idl::DroneState s{};
    s.drone_id = o.drone_id;
    const double t = pos.number(line, row, c_t);
    s.stamp_ns = ms_to_ns(pos, line, t);
    for (std::size_t k = 0; k < 3; ++k) {
      s.position_m[k] = static_cast<float>(pos.number(line, row, c_p[k]));
    }
    for (std::size_t k = 0; k < 3; ++k) {
      s.velocity_mps[k] = static_cast<float>(pos.number(line, row, c_v[k]));
    }
    if (!attitude.empty()) {
      const std::array<double, 3>& rpy = nearest_attitude(attitude, t);
      s.roll_deg = static_cast<float>(rpy[0]);
      s.pitch_deg = static_cast<float>(-rpy[1]);  // the legacy inverted sign, fixed
      s.yaw_deg = static_cast<float>(rpy[2]);
    }
    body_velocity(&s);
    const bool airborne = s.position_m[2] > 0.2F;
    s.flight_mode =
        o.always_flying || airborne ? idl::FlightMode::kFlying : idl::FlightMode::kLanded;
    s.battery_state = idl::BatteryState::kOnBattery;
    s.battery_v = o.battery_v;
    states.push_back(s);
  }
  if (states.empty()) throw DatasetError(rec.shown("state_Crazyflie_group00.csv") + ": no rows");
  return states;
}

/// The states in time order, after a first one 100 ms before the first frame: the log rows
/// start 0.1-0.3 s after it, and the golden files assume the first frame finds the drone
/// flying ("state right after take-off").
void add_states(std::vector<idl::DroneState> states, std::uint64_t first_frame_ns,
                std::uint16_t channel, std::vector<Out>* out) {
  idl::DroneState first = states.front();
  first.stamp_ns = first_frame_ns >= 100 * kNsPerMs ? first_frame_ns - 100 * kNsPerMs : 0;
  if (first.stamp_ns < states.front().stamp_ns) states.insert(states.begin(), first);
  for (std::size_t i = 0; i < states.size(); ++i) {
    states[i].seq = static_cast<std::uint32_t>(i);
    out->push_back({channel, states[i].stamp_ns, idl::cdr::encoded(states[i])});
  }
}

/// One Vicon row as a state: position and the quaternion as ZYX angles in a z-up frame (roll
/// right side down +, pitch nose down +, yaw CCW +).
idl::DroneState vicon_state(const CsvTable& vicon, std::size_t line,
                            const std::vector<std::string>& row, const std::size_t (&p)[3],
                            const std::size_t (&q)[4]) {
  idl::DroneState s{};
  for (std::size_t k = 0; k < 3; ++k) {
    s.position_m[k] = static_cast<float>(vicon.number(line, row, p[k]));
  }
  const double w = vicon.number(line, row, q[0]);
  const double x = vicon.number(line, row, q[1]);
  const double y = vicon.number(line, row, q[2]);
  const double z = vicon.number(line, row, q[3]);
  s.roll_deg = static_cast<float>(
      world::rad_to_deg(std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))));
  s.pitch_deg =
      static_cast<float>(world::rad_to_deg(std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0))));
  s.yaw_deg = static_cast<float>(
      world::rad_to_deg(std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))));
  s.flight_mode = idl::FlightMode::kFlying;
  return s;
}

using TimedStates = std::vector<std::pair<double, idl::DroneState>>;  // (ms, state)

/// Runs of equal stamps spread evenly up to the next stamp (83 % of the Vicon rows repeat the
/// previous one: the logger stamped them with the drone clock), then velocities from the
/// neighbouring positions.
void add_object_track(TimedStates& rows, std::uint16_t channel, std::vector<Out>* out) {
  std::vector<double> times(rows.size());
  for (std::size_t i = 0; i < rows.size();) {
    std::size_t j = i;
    while (j < rows.size() && rows[j].first == rows[i].first) ++j;
    const double next = j < rows.size() ? rows[j].first : rows[i].first + 10.0;
    for (std::size_t k = i; k < j; ++k) {
      times[k] = rows[i].first +
                 (next - rows[i].first) * static_cast<double>(k - i) / static_cast<double>(j - i);
    }
    i = j;
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    idl::DroneState& s = rows[i].second;
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = i + 1 < rows.size() ? i + 1 : i;
    const double dt = (times[b] - times[a]) * 1e-3;
    for (std::size_t k = 0; k < 3 && dt > 0; ++k) {
      s.velocity_mps[k] = static_cast<float>(
          static_cast<double>(rows[b].second.position_m[k] - rows[a].second.position_m[k]) / dt);
    }
    body_velocity(&s);
    s.seq = static_cast<std::uint32_t>(i);
    s.stamp_ns = static_cast<std::uint64_t>(std::llround(times[i] * 1e6));
    out->push_back({channel, s.stamp_ns, idl::cdr::encoded(s)});
  }
}

/// Vicon: "Drone" (and "Surface", the obstacle panel, as drone 0) on tofpilot/truth.
/// `open_channel` is called once the header is known to be good.
template <typename OpenChannel>
void add_vicon(const CsvTable& vicon, const DatasetImportOptions& o, OpenChannel&& open_channel,
               std::vector<Out>* out) {
  const std::size_t v_name = vicon.column("name");
  const std::size_t v_t = vicon.column("timeStamp");
  const std::size_t v_p[3] = {vicon.column("posx"), vicon.column("posy"), vicon.column("posz")};
  const std::size_t v_q[4] = {vicon.column("qw"), vicon.column("qx"), vicon.column("qy"),
                              vicon.column("qz")};
  const std::uint16_t channel = open_channel();
  std::map<std::string, TimedStates> by_object;
  for (const auto& [line, row] : vicon.rows) {
    const std::string& name = row[v_name];
    if (name != "Drone" && name != "Surface") {
      vicon.fail(line, "unknown object '" + name + "' (Drone or Surface)");
    }
    const double t = vicon.number(line, row, v_t);
    idl::DroneState s = vicon_state(vicon, line, row, v_p, v_q);
    s.drone_id = name == "Drone" ? o.drone_id : 0;
    s.battery_v = o.battery_v;
    by_object[name].push_back({t, s});
  }
  for (auto& [name, rows] : by_object) add_object_track(rows, channel, out);
}

/// The golden decisions CSV: --golden, else ../matrix_tof_golden/<Group>/<Record>.csv beside
/// the dataset if it is there; empty for none.
std::filesystem::path find_golden(const Record& rec, const DatasetImportOptions& o) {
  if (o.golden == "-") return {};
  if (!o.golden.empty()) return o.golden;
  const auto group = rec.dir.parent_path();
  const auto candidate = group.parent_path().parent_path() / "matrix_tof_golden" /
                         group.filename() / (rec.name + ".csv");
  return std::filesystem::exists(candidate) ? candidate : std::filesystem::path{};
}

/// The golden decisions, one per frame (frame_index must count from 0).
void add_golden(const CsvTable& g, const std::vector<dataset::TofRecordFrame>& frames,
                std::uint16_t drone_id, std::uint16_t channel, std::vector<Out>* out) {
  const std::size_t cols[] = {
      g.column("frame_index"),  g.column("n_groups"),      g.column("sel_min_mm"),
      g.column("sel_top"),      g.column("sel_bottom"),    g.column("sel_left"),
      g.column("sel_right"),    g.column("sel_mean_row"),  g.column("sel_mean_col"),
      g.column("sel_pixels"),   g.column("cmd_vx"),        g.column("cmd_vz"),
      g.column("cmd_turn_raw"), g.column("cmd_turn_out"),  g.column("sp_vx"),
      g.column("sp_z"),         g.column("sp_yawrate_dps")};
  for (std::size_t i = 0; i < g.rows.size(); ++i) {
    const auto& [line, row] = g.rows[i];
    const auto num = [&](std::size_t k) { return g.number(line, row, cols[k]); };
    if (static_cast<std::size_t>(num(0)) != i)
      g.fail(line, "frame_index is not " + std::to_string(i));
    idl::AvoidanceDecision d{};
    d.drone_id = drone_id;
    d.group_count = static_cast<std::uint8_t>(num(1));
    d.has_target = !row[cols[2]].empty();
    if (d.has_target) {
      d.target_min_distance_mm = static_cast<std::int16_t>(num(2));
      d.target_top_row = static_cast<std::uint8_t>(num(3));
      d.target_bottom_row = static_cast<std::uint8_t>(num(4));
      d.target_left_col = static_cast<std::uint8_t>(num(5));
      d.target_right_col = static_cast<std::uint8_t>(num(6));
      d.target_mean_row = static_cast<float>(num(7));
      d.target_mean_col = static_cast<float>(num(8));
      d.target_pixels = static_cast<std::uint8_t>(num(9));
    }
    d.cmd_vx = static_cast<float>(num(10));
    d.cmd_vz = static_cast<float>(num(11));
    d.cmd_turn_raw = static_cast<float>(num(12));
    d.cmd_turn_out = static_cast<float>(num(13));
    d.sp_vx_mps = static_cast<float>(num(14));
    d.sp_z_m = static_cast<float>(num(15));
    d.sp_yaw_rate_dps = static_cast<float>(num(16));
    d.frame_seq = static_cast<std::uint32_t>(i);
    d.stamp_ns = static_cast<std::uint64_t>(frames[i].timestamp_ms) * kNsPerMs;
    out->push_back({channel, d.stamp_ns, idl::cdr::encoded(d)});
  }
}

Record open_record(const std::filesystem::path& path) {
  // "O4/" names the same record as "O4".
  std::filesystem::path dir = path.lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();
  if (!std::filesystem::is_directory(dir)) {
    throw DatasetError(dir.string() +
                       ": not a directory (expected a record such as "
                       "../shared/datasets/matrix_tof/Object/O4)");
  }
  return {dir, dir.filename().string()};
}

}  // namespace

namespace {

/// Every message checked as the DDS layer would (floats finite, enums named, ...) before it is
/// stored: 1e300 in a float column is +inf, and must not become a "valid" recording.
void check_messages(const std::vector<Out>& out,
                    const std::map<std::uint16_t, std::string>& topic_of) {
  for (const Out& m : out) {
    const auto kind = idl::find_topic(topic_of.at(m.channel))->kind;
    std::string why;
    switch (kind) {
#define TOFPILOT_IMPORT_CHECK(Name, snake, FIELDS)           \
  case idl::MessageKind::k##Name: {                          \
    idl::Name msg{};                                         \
    if (!idl::cdr::decode(m.payload, &msg).ok()) {           \
      why = "does not decode";                               \
    } else if (const auto v = dds::validate(msg); !v.ok()) { \
      why = std::string(dds::to_string(v.error()));          \
    }                                                        \
    break;                                                   \
  }
      TOFPILOT_MESSAGES(TOFPILOT_IMPORT_CHECK)
#undef TOFPILOT_IMPORT_CHECK
    }
    if (!why.empty()) {
      throw DatasetError(topic_of.at(m.channel) + " at " +
                         std::to_string(static_cast<double>(m.time_ns) * 1e-9) +
                         " s of the record: the message would be invalid (" + why +
                         "): a value in the record is out of range");
    }
  }
}

/// The import itself, into `path`.
DatasetImportReport import_dataset_to(const DatasetImportOptions& o,
                                      const std::filesystem::path& path);

}  // namespace

DatasetImportReport import_dataset(const DatasetImportOptions& o) {
  // Written as <output>.partial and renamed only when complete: a failed import leaves a good
  // file of the same name as it was, never an empty or cut one.
  const std::filesystem::path partial = o.output.string() + ".partial";
  try {
    DatasetImportReport report = import_dataset_to(o, partial);
    std::filesystem::rename(partial, o.output);
    return report;
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(partial, ec);
    throw;
  }
}

namespace {

DatasetImportReport import_dataset_to(const DatasetImportOptions& o,
                                      const std::filesystem::path& path) {
  const Record rec = open_record(o.record);
  DatasetImportReport report;
  std::vector<Out> out;
  mcap::WriterOptions wo;
  wo.compression = o.compression;
  mcap::Writer writer(path, wo);
  RecordingChannels channels(&writer);
  std::map<std::uint16_t, std::string> topic_of;  // channel id -> topic, for the counts
  const auto channel = [&](const char* topic) {
    const std::uint16_t id = channels.channel(*idl::find_topic(topic));
    topic_of[id] = topic;
    return id;
  };
  const std::uint16_t depth_ch = channel("tofpilot/depth");
  const std::uint16_t state_ch = channel("tofpilot/state");

  const std::vector<dataset::TofRecordFrame> frames = read_frames(rec);
  add_depth(frames, o.drone_id, depth_ch, &out);
  add_states(read_states(rec, o), out.front().time_ns, state_ch, &out);
  if (std::filesystem::exists(rec.dir / "state_Vicon.csv")) {
    const CsvTable vicon =
        read_csv_table(rec.dir / "state_Vicon.csv", rec.shown("state_Vicon.csv"));
    if (!vicon.rows.empty())
      add_vicon(
          vicon, o, [&] { return channel("tofpilot/truth"); }, &out);
  }
  const std::filesystem::path golden = find_golden(rec, o);
  if (!golden.empty()) {
    const CsvTable g = read_csv_table(golden, golden.filename().string());
    if (g.rows.size() != frames.size()) {
      throw DatasetError(g.name + ": " + std::to_string(g.rows.size()) + " rows for " +
                         std::to_string(frames.size()) + " frames in " +
                         rec.shown("state_ToF.csv"));
    }
    // Channel metadata says which fields are the golden files' (branch and dead_end are not).
    const std::uint16_t decision_ch = channel("tofpilot/decision");
    writer.add_metadata("tofpilot.golden", {{"topic", "tofpilot/decision"},
                                            {"file", golden.string()},
                                            {"fields_not_in_golden", "branch dead_end"}});
    add_golden(g, frames, o.drone_id, decision_ch, &out);
    report.golden = golden;
  }

  writer.add_metadata("tofpilot", {{"source", "Matrix ToF flight dataset (GPL-3.0)"},
                                   {"record", rec.dir.string()},
                                   {"clock", "the record's own ms clock (Crazyflie uptime)"},
                                   {"battery_v", "not in the dataset: written as nominal"},
                                   {"flight_mode", o.always_flying ? "always flying" : "z > 0.2 m"},
                                   {"truth", "Vicon frame; drone_id 0 is the panel 'Surface'"},
                                   {"importer", "tofpilot import-dataset"}});
  // In time order (stable: frames with equal stamps keep their file order).
  std::stable_sort(out.begin(), out.end(),
                   [](const Out& a, const Out& b) { return a.time_ns < b.time_ns; });
  check_messages(out, topic_of);
  std::uint32_t sequence = 0;
  for (const Out& m : out) {
    writer.write(m.channel, sequence++, m.time_ns, m.time_ns, m.payload);
    ++report.messages[topic_of.at(m.channel)];
  }
  writer.close();
  report.duration_s =
      out.empty() ? 0.0 : static_cast<double>(out.back().time_ns - out.front().time_ns) * 1e-9;
  return report;
}

}  // namespace

}  // namespace tofpilot::ground::cli
