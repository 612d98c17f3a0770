// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/bridge/crazyflie_client.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <nlohmann/json.hpp>

namespace tofpilot::bridge {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::uint8_t kStateBlock = 1;
constexpr std::uint8_t kStatusBlock = 2;

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

const char* errno_name(std::uint8_t e) {
  switch (e) {
    case protocol::kErrNoEnt: return "ENOENT";
    case protocol::kErrExist: return "EEXIST";
    case protocol::kErrNoMem: return "ENOMEM";
    case protocol::kErr2Big: return "E2BIG";
    default: return "error";
  }
}

}  // namespace

// ---- TocCache -------------------------------------------------------------------------------

std::filesystem::path TocCache::default_dir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') {
    return std::filesystem::path(xdg) / "tofpilot" / "toc";
  }
  const char* home = std::getenv("HOME");
  return std::filesystem::path(home != nullptr ? home : ".") / ".cache" / "tofpilot" / "toc";
}

std::filesystem::path TocCache::file(std::uint8_t port, std::uint32_t crc) const {
  char name[32];
  std::snprintf(name, sizeof name, "%s-%08x.json", port == 5 ? "log" : "param", crc);
  return dir_ / name;
}

std::optional<protocol::Toc> TocCache::load(std::uint8_t port, std::uint32_t crc,
                                            std::uint16_t count) {
  const auto path = file(port, crc);
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    protocol::Toc toc;
    toc.port = j.at("port").get<std::uint8_t>();
    toc.crc = j.at("crc").get<std::uint32_t>();
    for (const auto& i : j.at("items")) {
      toc.items.push_back({i.at("id").get<std::uint16_t>(), i.at("type").get<std::uint8_t>(),
                           i.at("group").get<std::string>(), i.at("name").get<std::string>()});
    }
    bool ok = toc.port == port && toc.crc == crc && toc.items.size() == count;
    for (std::size_t k = 0; ok && k < toc.items.size(); ++k) ok = toc.items[k].id == k;
    if (!ok) {
      ++corrupt_;
      return std::nullopt;
    }
    return toc;
  } catch (const std::exception&) {
    ++corrupt_;
    return std::nullopt;
  }
}

void TocCache::store(const protocol::Toc& toc) {
  nlohmann::json j;
  j["port"] = toc.port;
  j["crc"] = toc.crc;
  j["items"] = nlohmann::json::array();
  for (const protocol::TocItem& i : toc.items) {
    j["items"].push_back({{"id", i.id}, {"type", i.type}, {"group", i.group}, {"name", i.name}});
  }
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  const auto path = file(toc.port, toc.crc);
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) return;
    out << j.dump(1) << "\n";
    if (!out) return;
  }
  std::filesystem::rename(tmp, path, ec);  // whole files only: a reader never sees half
}

// ---- CrazyflieClient ------------------------------------------------------------------------

CrazyflieClient::CrazyflieClient(Link& link, Options options) : link_(link), options_(options) {}

std::optional<protocol::CrtpPacket> CrazyflieClient::request(
    const protocol::CrtpPacket& req,
    const std::function<bool(const protocol::CrtpPacket&)>& match) {
  for (int attempt = 0; attempt < options_.request_tries; ++attempt) {
    link_.send(req);
    const auto end = Clock::now() + options_.request_timeout;
    // At least one receive per try, so a zero timeout still takes what is already there.
    for (bool first = true;; first = false) {
      const auto now = Clock::now();
      if (now >= end && !first) break;
      const auto left = now >= end
                            ? std::chrono::milliseconds(0)
                            : std::chrono::duration_cast<std::chrono::milliseconds>(end - now) +
                                  std::chrono::milliseconds(1);
      const auto p = link_.receive(left);
      if (!p) {
        if (now >= end) break;
        continue;
      }
      if (match(*p)) return p;
      dispatch(*p);
    }
  }
  return std::nullopt;
}

void CrazyflieClient::dispatch(const protocol::CrtpPacket& p) {
  const auto port = static_cast<protocol::CrtpPort>(p.port);
  if (port == protocol::CrtpPort::kLog && p.channel == 2) {
    on_log_data(p);
  } else if (port == protocol::CrtpPort::kPlatform && p.channel == protocol::kAppChannel) {
    if (auto f = tof_.push(p)) frames_.push_back(*f);
  } else if (port == protocol::CrtpPort::kConsole) {
    counters_.console_bytes += p.size;
  } else if (port == protocol::CrtpPort::kHighLevel && p.channel == 0 && p.size >= 4) {
    // The high-level commander's answer to a take-off or land: byte 3 is the errno.
    if (p.payload[3] != 0) ++counters_.hl_refused;
  } else if (port == protocol::CrtpPort::kLink && p.channel == 0 && p.size == 4) {
    const std::uint32_t tag = *protocol::read_le<std::uint32_t>(p.data(), 0);
    const auto it =
        std::find_if(echoes_.begin(), echoes_.end(), [&](const auto& e) { return e.first == tag; });
    if (it == echoes_.end()) {
      ++counters_.unknown_packets;  // an echo we did not send (or answered twice)
    } else {
      round_trips_ms_.push_back(
          std::chrono::duration<double, std::milli>(Clock::now() - it->second).count());
      echoes_.erase(it);
    }
  } else {
    ++counters_.unknown_packets;  // unknown port, or a late/duplicate reply nobody waits for
  }
}

bool CrazyflieClient::fetch_toc(protocol::CrtpPort port, protocol::Toc* out) {
  const char* what = port == protocol::CrtpPort::kLog ? "log" : "param";
  for (int round = 0; round < 3; ++round) {
    const auto info_packet =
        request(protocol::toc_info_request(port), [&](const protocol::CrtpPacket& p) {
          return protocol::parse_toc_info(p, port).has_value();
        });
    if (!info_packet) {
      error_ = std::string("no answer to the ") + what + " TOC info request";
      return false;
    }
    const protocol::TocInfo info = *protocol::parse_toc_info(*info_packet, port);
    if (options_.cache != nullptr) {
      const std::uint64_t corrupt_before = options_.cache->corrupt();
      if (auto cached =
              options_.cache->load(static_cast<std::uint8_t>(port), info.crc, info.count)) {
        *out = std::move(*cached);
        ++counters_.toc_cache_hits;
        return true;
      }
      counters_.toc_crc_mismatches += options_.cache->corrupt() - corrupt_before;
    }
    protocol::Toc toc;
    toc.port = static_cast<std::uint8_t>(port);
    toc.crc = info.crc;
    for (std::uint16_t id = 0; id < info.count; ++id) {
      const auto item_packet =
          request(protocol::toc_item_request(port, id), [&](const protocol::CrtpPacket& p) {
            return protocol::toc_item_reply_id(p, port) == id;
          });
      if (!item_packet) {
        error_ = std::string("no answer for ") + what + " TOC item " + std::to_string(id) + " of " +
                 std::to_string(info.count);
        return false;
      }
      auto item = protocol::parse_toc_item(*item_packet, port);
      if (!item) {
        error_ = std::string("malformed ") + what + " TOC item " + std::to_string(id);
        return false;
      }
      toc.items.push_back(std::move(*item));
    }
    // The TOC must not have changed meanwhile (another firmware booted under us).
    const auto again =
        request(protocol::toc_info_request(port), [&](const protocol::CrtpPacket& p) {
          return protocol::parse_toc_info(p, port).has_value();
        });
    if (again && protocol::parse_toc_info(*again, port)->crc == info.crc) {
      ++counters_.toc_downloads;
      if (options_.cache != nullptr) options_.cache->store(toc);
      *out = std::move(toc);
      return true;
    }
    ++counters_.toc_crc_mismatches;
  }
  error_ = std::string("the ") + what + " TOC kept changing while it was downloaded";
  return false;
}

bool CrazyflieClient::setup_log_blocks() {
  const auto reset = request(protocol::log_reset(), [](const protocol::CrtpPacket& p) {
    const auto r = protocol::parse_log_control_reply(p);
    return r && r->command == protocol::kLogReset;
  });
  if (!reset) {
    error_ = "no answer to the log reset";
    return false;
  }
  blocks_.clear();
  have_mode_ = log_toc_.find("tofpilot.flightMode") != nullptr;
  struct Want {
    const char* name;
    std::uint8_t type;
    float* target;
  };
  const std::vector<Want> state{
      {"stateEstimate.x", 7, &raw_.x},   {"stateEstimate.y", 7, &raw_.y},
      {"stateEstimate.z", 7, &raw_.z},   {"stateEstimate.vx", 7, &raw_.vx},
      {"stateEstimate.vy", 7, &raw_.vy}, {"stateEstimate.vz", 7, &raw_.vz}};
  std::vector<Want> status{
      {"stateEstimate.roll", 8, &raw_.roll}, {"stateEstimate.pitch", 8, &raw_.pitch},
      {"stateEstimate.yaw", 8, &raw_.yaw},   {"pm.vbat", 7, &raw_.vbat},
      {"pm.state", 4, &raw_.pm_state},       {"supervisor.info", 2, &raw_.info}};
  if (have_mode_) status.push_back({"tofpilot.flightMode", 1, &raw_.mode});
  for (const auto& [block_id, wants] :
       {std::pair{kStateBlock, state}, std::pair{kStatusBlock, status}}) {
    const std::uint8_t id = block_id;  // (clang 14 lambdas cannot capture a structured binding)
    Block b;
    b.id = id;
    std::vector<protocol::LogOp> ops;
    for (const Want& w : wants) {
      const protocol::TocItem* item = log_toc_.find(w.name);
      if (item == nullptr) {
        error_ = std::string("log variable ") + w.name + " is not in the drone's TOC";
        return false;
      }
      b.vars.emplace_back(item->id, w.type);
      b.targets.push_back(w.target);
      ops.push_back({item->id, w.type});
    }
    const auto create = protocol::log_create_block(id, ops);
    if (!create) {
      error_ = "log block " + std::to_string(id) + " does not fit 26 bytes";
      return false;
    }
    auto control = [&](const protocol::CrtpPacket& req, std::uint8_t cmd) {
      return request(req, [&](const protocol::CrtpPacket& p) {
        const auto r = protocol::parse_log_control_reply(p);
        return r && r->command == cmd && r->block_id == id;
      });
    };
    const auto created = control(*create, protocol::kLogCreateBlockV2);
    if (!created || protocol::parse_log_control_reply(*created)->error != 0) {
      error_ =
          "log block " + std::to_string(id) + " not created: " +
          (created ? errno_name(protocol::parse_log_control_reply(*created)->error) : "no answer");
      return false;
    }
    const auto started = control(protocol::log_start_block(id, options_.state_period_ms),
                                 protocol::kLogStartBlockV2);
    if (!started || protocol::parse_log_control_reply(*started)->error != 0) {
      error_ = "log block " + std::to_string(id) + " not started";
      return false;
    }
    blocks_.push_back(std::move(b));
  }
  return true;
}

bool CrazyflieClient::connect() {
  connected_ = false;
  error_.clear();
  const auto version =
      request(protocol::protocol_version_request(), [](const protocol::CrtpPacket& p) {
        return protocol::parse_protocol_version(p).has_value();
      });
  if (!version) {
    error_ = "no answer to the protocol version query (drone off, out of range, or wrong URI?)";
    return false;
  }
  protocol_.version = *protocol::parse_protocol_version(*version);
  if (!fetch_toc(protocol::CrtpPort::kLog, &log_toc_) ||
      !fetch_toc(protocol::CrtpPort::kParam, &param_toc_) || !setup_log_blocks()) {
    return false;
  }
  stamps_.reset();
  clock_.reset();  // it may have rebooted: a new clock
  connected_ = true;
  return true;
}

void CrazyflieClient::on_log_data(const protocol::CrtpPacket& p) {
  const auto d = protocol::parse_log_data(p);
  if (!d) {
    ++counters_.bad_log_data;
    return;
  }
  const Block* block = nullptr;
  for (const Block& b : blocks_) {
    if (b.id == d->block_id) block = &b;
  }
  if (block == nullptr) {
    ++counters_.unknown_log_blocks;
    return;
  }
  // Decode everything before storing anything: a short packet changes nothing.
  std::array<double, 16> values{};
  std::size_t offset = 0;
  for (std::size_t i = 0; i < block->vars.size(); ++i) {
    const auto v = protocol::read_log_value(d->values, offset, block->vars[i].second);
    if (!v) {
      ++counters_.bad_log_data;
      return;
    }
    values[i] = *v;
    offset += protocol::log_type_size(block->vars[i].second);
  }
  for (std::size_t i = 0; i < block->vars.size(); ++i) {
    *block->targets[i] = static_cast<float>(values[i]);
  }
  const std::uint32_t reboots_before = stamps_.reboots();
  const std::uint64_t ms = stamps_.unwrap(d->stamp24_ms);
  if (stamps_.reboots() != reboots_before) {
    ++counters_.reboots;
    clock_.reset();
  }
  if (block->id != kStateBlock) return;
  clock_.add(steady_ns(), static_cast<std::int64_t>(ms) * 1'000'000);
  CrazyflieTelemetry t;
  t.drone_ms = ms;
  t.position_m = {raw_.x, raw_.y, raw_.z};
  t.velocity_mps = {raw_.vx, raw_.vy, raw_.vz};
  t.roll_deg = raw_.roll;
  t.pitch_deg = -raw_.pitch;  // stateEstimate.pitch has the legacy inverted sign
  t.yaw_deg = raw_.yaw;
  t.battery_v = raw_.vbat;
  t.pm_state = static_cast<std::int8_t>(raw_.pm_state);
  t.supervisor_info = static_cast<std::uint16_t>(raw_.info);
  if (have_mode_) t.flight_mode = static_cast<std::uint8_t>(raw_.mode);
  telemetry_ = t;
  ++counters_.telemetry;
}

void CrazyflieClient::poll(std::chrono::milliseconds timeout) {
  // Waits up to `timeout` for the first packet, then takes what is already there and returns
  // at once: a frame is passed on as soon as its last chunk is in, not at the end of a window.
  // Bounded, so a drone that never stops sending cannot keep the caller here.
  auto p = link_.receive(timeout);
  for (int n = 0; p && n < 256; ++n) {
    dispatch(*p);
    p = link_.receive(std::chrono::milliseconds(0));
  }
}

std::optional<CrazyflieTelemetry> CrazyflieClient::take_telemetry() {
  auto t = telemetry_;
  telemetry_.reset();
  return t;
}

std::vector<protocol::TofFrameData> CrazyflieClient::take_frames() {
  std::vector<protocol::TofFrameData> out;
  out.swap(frames_);
  return out;
}

void CrazyflieClient::hover(float vx_mps, float vy_mps, float yaw_rate_dps, float z_m) {
  link_.send(protocol::hover_setpoint(vx_mps, vy_mps, yaw_rate_dps, z_m, protocol_));
}
void CrazyflieClient::stop() { link_.send(protocol::stop_setpoint()); }
void CrazyflieClient::notify_setpoint_stop() { link_.send(protocol::notify_setpoint_stop()); }
void CrazyflieClient::take_off(float height_m, float duration_s) {
  link_.send(protocol::high_level_takeoff(height_m, duration_s));
}
void CrazyflieClient::land(float height_m, float duration_s) {
  link_.send(protocol::high_level_land(height_m, duration_s));
}
void CrazyflieClient::emergency_stop() { link_.send(protocol::emergency_stop(protocol_)); }

void CrazyflieClient::send_echo() {
  const std::uint32_t tag = ++echo_tag_;
  const std::array<std::uint8_t, 4> body{
      static_cast<std::uint8_t>(tag), static_cast<std::uint8_t>(tag >> 8),
      static_cast<std::uint8_t>(tag >> 16), static_cast<std::uint8_t>(tag >> 24)};
  if (echoes_.size() >= 16) echoes_.erase(echoes_.begin());  // lost ones: never answered
  echoes_.emplace_back(tag, Clock::now());
  link_.send(*protocol::make_packet(protocol::CrtpPort::kLink, 0, body));
}

std::vector<double> CrazyflieClient::take_round_trips_ms() {
  std::vector<double> out;
  out.swap(round_trips_ms_);
  return out;
}

std::optional<double> CrazyflieClient::get_param(std::string_view name) {
  const protocol::TocItem* item = param_toc_.find(name);
  if (item == nullptr) {
    error_ = "unknown parameter '" + std::string(name) + "'";
    return std::nullopt;
  }
  const std::uint16_t id = item->id;
  const auto r = request(protocol::param_read_request(id), [&](const protocol::CrtpPacket& p) {
    const auto reply = protocol::parse_param_read_reply(p, std::nullopt);
    return reply && reply->id == id;
  });
  if (!r) {
    error_ = "no answer reading parameter '" + std::string(name) + "'";
    return std::nullopt;
  }
  const auto reply = protocol::parse_param_read_reply(*r, item->type);
  if (reply->error != 0 || !reply->value) {
    error_ = "parameter '" + std::string(name) + "' could not be read (error " +
             std::to_string(reply->error) + ")";
    return std::nullopt;
  }
  return reply->value;
}

bool CrazyflieClient::set_param(std::string_view name, double value) {
  const protocol::TocItem* item = param_toc_.find(name);
  if (item == nullptr) {
    error_ = "unknown parameter '" + std::string(name) + "'";
    return false;
  }
  if ((item->type & protocol::kParamReadOnly) != 0) {
    // The firmware would not even answer (crtp.md §10).
    error_ = "parameter '" + std::string(name) + "' is read-only";
    return false;
  }
  const auto req = protocol::param_write_request(item->id, item->type, value);
  if (!req) {
    error_ = "parameter '" + std::string(name) + "' has a type this bridge cannot write";
    return false;
  }
  const std::uint16_t id = item->id;
  const auto r = request(*req, [&](const protocol::CrtpPacket& p) {
    const auto reply = protocol::parse_param_write_reply(p, item->type);
    return reply && reply->id == id;
  });
  if (!r) {
    error_ = "no answer writing parameter '" + std::string(name) + "'";
    return false;
  }
  const auto reply = protocol::parse_param_write_reply(*r, item->type);
  if (!reply->value) {
    error_ = "parameter '" + std::string(name) + "' refused (error " +
             std::to_string(reply->error) + ")";
    return false;
  }
  return true;
}

}  // namespace tofpilot::bridge
