// SPDX-License-Identifier: Apache-2.0
// Host side of tools/m4-bench.
//
//   tofpilot_m4_bench_host prepare --frames-out F --expected-out E [--records-out R] CSV...
//     Reads every state_ToF.csv (in the order given), writes the frames for the bare-metal
//     harness (F), the host core's decisions on them (E) and a record list (R: one line per
//     record, "<group>\t<name>\t<frames>\t<path>"). Formats: ../bench_record.hpp.
//
//   tofpilot_m4_bench_host compare --expected E --actual A [--records R] [--deltas D]
//                                  [--show N] [--per-record]
//     Compares the guest's decisions (A) with the host's (E) word by word and reports the
//     number of mismatching frames and the first N mismatches (default 10). With the
//     record list and the plugin's per-frame instruction counts (D: one decimal per line,
//     in frame order) it also prints per-group (and optionally per-record) statistics.
//
// Exit status: 0 = all frames equal, 1 = mismatches, 2 = usage, input or format error.
#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bench_record.hpp"

#include "tofpilot/dataset/csv_table.hpp"
#include "tofpilot/dataset/tof_csv.hpp"
#include "tofpilot/host/error.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/onboard/avoidance_core.hpp"
#include "tofpilot/onboard/tofpilot_policy.hpp"

namespace {

namespace m4 = tofpilot::onboard::m4bench;
namespace fs = std::filesystem;
using tofpilot::onboard::AvoidanceCore;
using tofpilot::onboard::FrameDecision;
using tofpilot::onboard::MotionEstimate;
using tofpilot::onboard::Resolution;
using tofpilot::onboard::TofpilotDecision;
using tofpilot::onboard::TofpilotPolicy;

using tofpilot::host::kExitOk;
constexpr int kExitMismatch = tofpilot::host::kExitRuntime;  // the M4 and the host disagree
constexpr int kExitError = tofpilot::host::kExitUsage;       // bad input or setup: nothing compared

class Failure : public tofpilot::Error {
 public:
  using tofpilot::Error::Error;
};
class UsageError : public Failure {
 public:
  using Failure::Failure;
};

constexpr std::string_view kUsage =
    "usage:\n"
    "  tofpilot_m4_bench_host prepare --frames-out F --expected-out E [--records-out R]\n"
    "                                 [--policy paper|tofpilot] CSV...\n"
    "  tofpilot_m4_bench_host compare --expected E --actual A [--records R] [--deltas D]\n"
    "                                 [--show N] [--per-record]\n";

struct RecordInfo {
  std::string group;
  std::string name;
  std::size_t frames = 0;
  std::string path;
};

// "<dataset>/Approach/A0/state_ToF.csv" -> group "Approach", name "Approach/A0".
RecordInfo describe_record(const fs::path& csv) {
  RecordInfo r;
  r.path = csv.string();
  const fs::path dir = csv.parent_path();
  const std::string leaf = dir.filename().string();
  const std::string parent = dir.parent_path().filename().string();
  if (leaf.empty()) {
    r.group = ".";
    r.name = csv.filename().string();
  } else if (parent.empty()) {
    r.group = leaf;
    r.name = leaf;
  } else {
    r.group = parent;
    r.name = parent + "/" + leaf;
  }
  return r;
}

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Failure("cannot open " + path);
  std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(in)),
                                 std::istreambuf_iterator<char>());
  if (in.bad()) throw Failure("cannot read " + path);
  return data;
}

void write_file(const std::string& path, const std::vector<std::uint8_t>& data) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Failure("cannot create " + path);
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  out.close();
  if (!out) throw Failure("cannot write " + path);
}

void append_u32(std::vector<std::uint8_t>* buf, std::uint32_t v) {
  std::array<std::uint8_t, 4> b{};
  m4::put_u32(b.data(), v);
  buf->insert(buf->end(), b.begin(), b.end());
}

std::uint32_t to_u32(std::size_t n, const char* what) {
  if (n > UINT32_MAX) throw Failure(std::string("too many ") + what);
  return static_cast<std::uint32_t>(n);
}

// --- prepare -------------------------------------------------------------------------------

/// One row of the state estimate: time, body velocity, yaw, height, pitch (nose down +).
struct StateRow {
  double t_ms = 0;
  MotionEstimate motion;
  double yaw_deg = 0;
};

/// The record's state estimate (state_Crazyflie_group00/01.csv beside its state_ToF.csv),
/// as `tofpilot import-dataset` reads it: velocity with the nearest attitude, the legacy
/// pitch sign fixed, the velocity turned into the body frame, the yaw rate from two rows.
std::vector<StateRow> read_motion(const fs::path& csv) {
  namespace ds = tofpilot::dataset;
  const fs::path dir = csv.parent_path();
  const ds::CsvTable pos = ds::read_csv_table(dir / "state_Crazyflie_group00.csv", "group00");
  const ds::CsvTable att = ds::read_csv_table(dir / "state_Crazyflie_group01.csv", "group01");
  std::vector<std::array<double, 3>> rpy_rows;  // t, pitch, yaw
  const std::size_t a_t = att.column("timeStamp"), a_p = att.column("stateEstimate.pitch"),
                    a_y = att.column("stateEstimate.yaw");
  for (const auto& [line, row] : att.rows) {
    rpy_rows.push_back(
        {att.number(line, row, a_t), att.number(line, row, a_p), att.number(line, row, a_y)});
  }
  if (rpy_rows.empty()) throw Failure(dir.string() + ": no attitude rows");
  const std::size_t c_t = pos.column("timeStamp"), c_z = pos.column("stateEstimate.z"),
                    c_vx = pos.column("stateEstimate.vx"), c_vy = pos.column("stateEstimate.vy");
  std::vector<StateRow> out;
  std::size_t k = 0;
  for (const auto& [line, row] : pos.rows) {
    StateRow s;
    s.t_ms = pos.number(line, row, c_t);
    while (k + 1 < rpy_rows.size() &&
           std::abs(rpy_rows[k + 1][0] - s.t_ms) <= std::abs(rpy_rows[k][0] - s.t_ms)) {
      ++k;
    }
    s.yaw_deg = rpy_rows[k][2];
    const double yaw = s.yaw_deg * 3.14159265358979323846 / 180.0;
    const double vx = pos.number(line, row, c_vx), vy = pos.number(line, row, c_vy);
    s.motion.vx_mps = static_cast<float>(std::cos(yaw) * vx + std::sin(yaw) * vy);
    s.motion.vy_mps = static_cast<float>(-std::sin(yaw) * vx + std::cos(yaw) * vy);
    s.motion.height_m = static_cast<float>(pos.number(line, row, c_z));
    s.motion.pitch_deg = static_cast<float>(-rpy_rows[k][1]);
    if (!out.empty() && s.t_ms > out.back().t_ms) {
      double turned = s.yaw_deg - out.back().yaw_deg;
      if (turned > 180.0) turned -= 360.0;
      if (turned < -180.0) turned += 360.0;
      s.motion.yaw_rate_dps = static_cast<float>(turned / ((s.t_ms - out.back().t_ms) * 1e-3));
    }
    out.push_back(s);
  }
  return out;
}

/// The last state before `t_ms` (the first one before the first state).
MotionEstimate motion_at(const std::vector<StateRow>& states, double t_ms) {
  const auto it = std::upper_bound(states.begin(), states.end(), t_ms,
                                   [](double t, const StateRow& s) { return t < s.t_ms; });
  return it == states.begin() ? states.front().motion : std::prev(it)->motion;
}

int prepare(const std::string& frames_out, const std::string& expected_out,
            const std::string& records_out, bool tofpilot_policy,
            const std::vector<std::string>& csvs) {
  if (csvs.empty()) throw UsageError("prepare: no state_ToF.csv given");
  std::vector<std::uint8_t> frames(m4::kFileHeaderBytes);
  std::vector<std::uint8_t> expected(m4::kFileHeaderBytes);
  std::ostringstream records;
  AvoidanceCore core;
  FrameDecision decision{};
  TofpilotPolicy tofpilot;
  TofpilotDecision tofpilot_decision{};
  std::array<std::uint8_t, m4::kFrameBytes> frame_bytes{};
  std::array<std::uint8_t, m4::kDecisionBytes> decision_bytes{};
  std::size_t total = 0;
  for (const std::string& csv : csvs) {
    const auto record = tofpilot::dataset::read_tof_csv(csv);
    RecordInfo info = describe_record(csv);
    info.frames = record.size();
    const std::uint32_t width =
        record.empty() || record.front().frame.resolution == Resolution::k8x8 ? 8u : 4u;
    append_u32(&frames, to_u32(record.size(), "frames"));
    append_u32(&frames, width);
    append_u32(&frames, tofpilot_policy ? m4::kPolicyTofpilot : m4::kPolicyPaper);
    append_u32(&expected, to_u32(record.size(), "frames"));
    core.reset();  // state right after take-off, as the guest does
    tofpilot.reset();
    const std::vector<StateRow> states =
        tofpilot_policy ? read_motion(csv) : std::vector<StateRow>{};
    for (const auto& f : record) {
      if ((f.frame.resolution == Resolution::k8x8 ? 8u : 4u) != width) {
        throw Failure(csv + ": mixed 4x4 and 8x8 frames");
      }
      m4::encode_frame(f.frame, frame_bytes.data());
      const MotionEstimate motion = tofpilot_policy
                                        ? motion_at(states, static_cast<double>(f.timestamp_ms))
                                        : MotionEstimate{};
      m4::encode_motion(motion, frame_bytes.data());
      frames.insert(frames.end(), frame_bytes.begin(), frame_bytes.end());
      if (tofpilot_policy) {
        tofpilot.decide(f.frame, motion, &tofpilot_decision);
        m4::encode_tofpilot_decision(tofpilot_decision, decision_bytes.data());
      } else {
        core.step(f.frame, &decision);
        m4::encode_decision(decision, decision_bytes.data());
      }
      expected.insert(expected.end(), decision_bytes.begin(), decision_bytes.end());
    }
    total += record.size();
    records << info.group << '\t' << info.name << '\t' << info.frames << '\t' << info.path << '\n';
  }
  const std::uint32_t n_records = to_u32(csvs.size(), "records");
  m4::put_file_header(frames.data(), m4::kFramesMagic, n_records, to_u32(total, "frames"));
  m4::put_file_header(expected.data(), m4::kDecisionsMagic,
                      static_cast<std::uint32_t>(m4::kDecisionWords), n_records);
  write_file(frames_out, frames);
  write_file(expected_out, expected);
  if (!records_out.empty()) {
    const std::string text = records.str();
    write_file(records_out, std::vector<std::uint8_t>(text.begin(), text.end()));
  }
  std::printf("m4-bench-host: prepared records=%u frames=%zu\n", n_records, total);
  return kExitOk;
}

// --- compare -------------------------------------------------------------------------------

// Frame counts per record of a decisions file, after checking its structure.
std::vector<std::size_t> decision_layout(const std::vector<std::uint8_t>& d,
                                         const std::string& name) {
  if (d.size() < m4::kFileHeaderBytes) throw Failure(name + ": truncated header");
  if (m4::get_u32(&d[0]) != m4::kDecisionsMagic || m4::get_u32(&d[4]) != m4::kFormatVersion) {
    throw Failure(name + ": not a decisions file (magic/version)");
  }
  if (m4::get_u32(&d[8]) != m4::kDecisionWords) {
    throw Failure(name + ": " + std::to_string(m4::get_u32(&d[8])) + " words per frame, expected " +
                  std::to_string(m4::kDecisionWords));
  }
  const std::uint32_t records = m4::get_u32(&d[12]);
  std::vector<std::size_t> counts;
  std::size_t pos = m4::kFileHeaderBytes;
  for (std::uint32_t r = 0; r < records; ++r) {
    if (d.size() - pos < m4::kDecisionRecordHeaderBytes) {
      throw Failure(name + ": truncated at record " + std::to_string(r));
    }
    const std::size_t n = m4::get_u32(&d[pos]);
    pos += m4::kDecisionRecordHeaderBytes;
    if ((d.size() - pos) / m4::kDecisionBytes < n) {
      throw Failure(name + ": truncated in record " + std::to_string(r));
    }
    pos += n * m4::kDecisionBytes;
    counts.push_back(n);
  }
  if (pos != d.size()) throw Failure(name + ": trailing bytes");
  return counts;
}

std::vector<RecordInfo> read_records(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Failure("cannot open " + path);
  std::vector<RecordInfo> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    RecordInfo r;
    std::string frames;
    if (!std::getline(fields, r.group, '\t') || !std::getline(fields, r.name, '\t') ||
        !std::getline(fields, frames, '\t')) {
      throw Failure(path + ": bad line '" + line + "'");
    }
    std::getline(fields, r.path);
    r.frames = std::stoul(frames);
    out.push_back(r);
  }
  return out;
}

std::vector<std::uint64_t> read_deltas(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Failure("cannot open " + path);
  std::vector<std::uint64_t> out;
  std::uint64_t v = 0;
  while (in >> v) out.push_back(v);
  if (!in.eof()) throw Failure(path + ": not a list of counts");
  return out;
}

std::string word_text(std::size_t field, std::uint32_t w) {
  char buf[64];
  if (m4::decision_word_is_float(field)) {
    float f = 0.0f;
    std::memcpy(&f, &w, sizeof f);
    std::snprintf(buf, sizeof buf, "%.9g (0x%08" PRIx32 ")", static_cast<double>(f), w);
  } else {
    std::snprintf(buf, sizeof buf, "%" PRId32, static_cast<std::int32_t>(w));
  }
  return buf;
}

// Nearest-rank percentile of sorted values (the plugin uses the same definition).
std::uint64_t percentile(const std::vector<std::uint64_t>& sorted, unsigned p) {
  if (sorted.empty()) return 0;
  std::size_t rank = (sorted.size() * p + 99) / 100;  // ceil(p/100 * n)
  if (rank == 0) rank = 1;
  return sorted[rank - 1];
}

void print_stats(const char* kind, const std::string& name, std::size_t records,
                 std::vector<std::uint64_t> v) {
  std::sort(v.begin(), v.end());
  long double sum = 0;
  for (const auto x : v) sum += static_cast<long double>(x);
  const double mean =
      v.empty() ? 0.0 : static_cast<double>(sum / static_cast<long double>(v.size()));
  std::printf("m4 %s %-12s records=%zu frames=%zu mean=%.1f min=%" PRIu64 " p50=%" PRIu64
              " p99=%" PRIu64 " max=%" PRIu64 "\n",
              kind, name.c_str(), records, v.size(), mean, v.empty() ? 0 : v.front(),
              percentile(v, 50), percentile(v, 99), v.empty() ? 0 : v.back());
}

int compare(const std::string& expected_path, const std::string& actual_path,
            const std::string& records_path, const std::string& deltas_path, std::size_t show,
            bool per_record) {
  const auto expected = read_file(expected_path);
  const auto actual = read_file(actual_path);
  const auto counts = decision_layout(expected, expected_path);
  if (decision_layout(actual, actual_path) != counts) {
    throw Failure(actual_path + ": record/frame counts differ from " + expected_path);
  }
  std::vector<RecordInfo> records;
  if (!records_path.empty()) {
    records = read_records(records_path);
    if (records.size() != counts.size()) throw Failure(records_path + ": wrong record count");
    for (std::size_t r = 0; r < counts.size(); ++r) {
      if (records[r].frames != counts[r]) throw Failure(records_path + ": wrong frame count");
    }
  }
  auto record_name = [&](std::size_t r) {
    return r < records.size() ? records[r].name : "record " + std::to_string(r);
  };

  std::size_t frames = 0;
  std::size_t bad_frames = 0;
  std::size_t bad_words = 0;
  std::size_t pos = m4::kFileHeaderBytes;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    pos += m4::kDecisionRecordHeaderBytes;
    for (std::size_t k = 0; k < counts[r]; ++k, ++frames, pos += m4::kDecisionBytes) {
      bool frame_bad = false;
      for (std::size_t i = 0; i < m4::kDecisionWords; ++i) {
        const std::uint32_t e = m4::get_u32(&expected[pos + 4 * i]);
        const std::uint32_t a = m4::get_u32(&actual[pos + 4 * i]);
        if (e == a) continue;
        frame_bad = true;
        ++bad_words;
        if (bad_words <= show) {
          std::printf("mismatch: %s frame %zu (csv line %zu) %s: host %s, m4 %s\n",
                      record_name(r).c_str(), k, 65 * k + 1, m4::kDecisionWordNames[i],
                      word_text(i, e).c_str(), word_text(i, a).c_str());
        }
      }
      if (frame_bad) ++bad_frames;
    }
  }

  if (!deltas_path.empty()) {
    const auto deltas = read_deltas(deltas_path);
    if (deltas.size() != frames) {
      throw Failure(deltas_path + ": " + std::to_string(deltas.size()) + " counts for " +
                    std::to_string(frames) + " frames");
    }
    std::map<std::string, std::pair<std::size_t, std::vector<std::uint64_t>>> groups;
    std::vector<std::string> group_order;
    std::size_t at = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
      const std::vector<std::uint64_t> mine(
          deltas.begin() + static_cast<std::ptrdiff_t>(at),
          deltas.begin() + static_cast<std::ptrdiff_t>(at + counts[r]));
      at += counts[r];
      const std::string g = r < records.size() ? records[r].group : "all";
      auto [it, inserted] = groups.try_emplace(g);
      if (inserted) group_order.push_back(g);
      it->second.first += 1;
      it->second.second.insert(it->second.second.end(), mine.begin(), mine.end());
      if (per_record) print_stats("record", record_name(r), 1, mine);
    }
    for (const auto& g : group_order) {
      print_stats("group ", g, groups[g].first, groups[g].second);
    }
    print_stats("all   ", "all", counts.size(), deltas);
  }

  std::printf("compare: records=%zu frames=%zu mismatching_frames=%zu mismatching_words=%zu\n",
              counts.size(), frames, bad_frames, bad_words);
  return bad_frames == 0 ? kExitOk : kExitMismatch;
}

// --- main ----------------------------------------------------------------------------------

int run(int argc, char** argv) {
  if (argc < 2) throw UsageError("missing mode");
  const std::string mode = argv[1];
  std::map<std::string, std::string> opt;
  std::vector<std::string> positional;
  bool per_record = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--per-record") {
      per_record = true;
    } else if (a.rfind("--", 0) == 0) {
      if (i + 1 >= argc) throw UsageError(a + " needs a value");
      opt[a] = argv[++i];
    } else {
      positional.push_back(a);
    }
  }
  auto take = [&](const std::string& key, bool required) {
    const auto it = opt.find(key);
    if (it == opt.end()) {
      if (required) throw UsageError(mode + ": " + key + " is required");
      return std::string();
    }
    std::string v = it->second;
    opt.erase(it);
    return v;
  };
  int rc = kExitError;
  if (mode == "prepare") {
    const auto f = take("--frames-out", true);
    const auto e = take("--expected-out", true);
    const auto r = take("--records-out", false);
    const auto policy = take("--policy", false);
    if (!policy.empty() && policy != "paper" && policy != "tofpilot") {
      throw UsageError("prepare: --policy is paper or tofpilot, not '" + policy + "'");
    }
    if (!opt.empty()) throw UsageError("prepare: unknown option " + opt.begin()->first);
    rc = prepare(f, e, r, policy == "tofpilot", positional);
  } else if (mode == "compare") {
    const auto e = take("--expected", true);
    const auto a = take("--actual", true);
    const auto r = take("--records", false);
    const auto d = take("--deltas", false);
    const auto s = take("--show", false);
    if (!opt.empty()) throw UsageError("compare: unknown option " + opt.begin()->first);
    if (!positional.empty()) throw UsageError("compare: unexpected argument " + positional[0]);
    rc = compare(e, a, r, d, s.empty() ? 10 : std::stoul(s), per_record);
  } else if (mode == "--help" || mode == "-h") {
    std::fputs(kUsage.data(), stdout);
    rc = kExitOk;
  } else {
    throw UsageError("unknown mode " + mode);
  }
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "m4-bench-host: error: %s\n%s", e.what(), kUsage.data());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "m4-bench-host: error: %s\n", e.what());
  }
  return kExitError;
}
