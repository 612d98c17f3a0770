// SPDX-License-Identifier: Apache-2.0
// The host side of one Crazyflie over any Link: the connect sequence of crtp.md §15 (protocol
// version, log and param TOCs with a CRC-keyed disk cache, log reset and blocks), then telemetry
// from log blocks (24-bit stamps unwrapped, clock offset estimated), ToF frames from the app
// channel, parameters by name, and the commands. Everything the drone sends that this does
// not understand is counted and dropped. One thread per client.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tofpilot/bridge/link.hpp"
#include "tofpilot/protocol/crazyflie_protocol.hpp"
#include "tofpilot/protocol/tof_framing.hpp"

namespace tofpilot::bridge {

/// TOCs on disk, one JSON file per port and CRC (`log-1a2b3c4d.json`): a drone with the same
/// firmware connects without downloading its TOC again.
class TocCache {
 public:
  explicit TocCache(std::filesystem::path dir) : dir_(std::move(dir)) {}
  /// `$XDG_CACHE_HOME/tofpilot/toc`, else `~/.cache/tofpilot/toc`.
  [[nodiscard]] static std::filesystem::path default_dir();
  /// The cached TOC for this port and CRC with `count` items; nullopt if absent. A file that
  /// does not match (another CRC inside, wrong count, unreadable) counts as `corrupt()`.
  [[nodiscard]] std::optional<protocol::Toc> load(std::uint8_t port, std::uint32_t crc,
                                                  std::uint16_t count);
  /// Best effort: a cache that cannot be written only costs a download next time.
  void store(const protocol::Toc& toc);
  [[nodiscard]] std::uint64_t corrupt() const noexcept { return corrupt_; }
  [[nodiscard]] std::filesystem::path file(std::uint8_t port, std::uint32_t crc) const;

 private:
  std::filesystem::path dir_;
  std::uint64_t corrupt_ = 0;
};

/// One state sample from the log blocks, on the drone's clock.
struct CrazyflieTelemetry {
  std::uint64_t drone_ms = 0;  ///< unwrapped ms since boot
  std::array<float, 3> position_m{};
  std::array<float, 3> velocity_mps{};
  float roll_deg = 0, pitch_deg = 0, yaw_deg = 0;  ///< pitch nose-down positive (sign fixed)
  float battery_v = 0;
  std::int8_t pm_state = 0;
  std::uint16_t supervisor_info = 0;
  std::optional<std::uint8_t> flight_mode;  ///< tofpilot.flightMode, when the drone has it
};

class CrazyflieClient {
 public:
  struct Options {
    TocCache* cache = nullptr;                       ///< nullptr: always download
    std::chrono::milliseconds request_timeout{200};  ///< per try (crtp.md §13: ~0.2 s)
    int request_tries = 5;
    std::uint16_t state_period_ms = 20;  ///< position/velocity and attitude/status blocks
  };
  struct Counters {
    std::uint64_t unknown_packets = 0;     ///< ports/channels/replies nobody asked for
    std::uint64_t toc_crc_mismatches = 0;  ///< a TOC changed while downloading, or stale cache
    std::uint64_t unknown_log_blocks = 0;  ///< data for a block this client did not create
    std::uint64_t bad_log_data = 0;        ///< data shorter than the block's values
    std::uint64_t toc_downloads = 0;
    std::uint64_t toc_cache_hits = 0;
    std::uint64_t telemetry = 0;
    std::uint64_t reboots = 0;  ///< the drone's clock went back
    std::uint64_t console_bytes = 0;
    std::uint64_t hl_refused = 0;  ///< take-off/land refused (EBUSY: setpoints not released)
  };

  CrazyflieClient(Link& link, Options options);

  /// The connect sequence (crtp.md §15). False with `error()` when the drone does not answer
  /// or refuses the log blocks; then call again later (reconnect). Safe to repeat: log blocks
  /// are always reset and created again.
  bool connect();
  [[nodiscard]] const std::string& error() const noexcept { return error_; }
  [[nodiscard]] bool connected() const noexcept { return connected_; }
  /// Waits up to `timeout` for a packet, then decodes it and everything already received
  /// (telemetry, ToF frames, console text) and returns.
  void poll(std::chrono::milliseconds timeout);
  /// The newest telemetry since the last call, if any.
  [[nodiscard]] std::optional<CrazyflieTelemetry> take_telemetry();
  /// ToF frames completed since the last call.
  [[nodiscard]] std::vector<protocol::TofFrameData> take_frames();
  /// Host steady-clock time the last telemetry or frame arrived (for the clock estimate).
  [[nodiscard]] protocol::ClockOffsetEstimator& clock() noexcept { return clock_; }

  // Commands (fire and forget; the commander is fed continuously by the caller).
  void hover(float vx_mps, float vy_mps, float yaw_rate_dps, float z_m);
  void stop();
  void notify_setpoint_stop();
  void take_off(float height_m, float duration_s);
  void land(float height_m, float duration_s);
  void emergency_stop();
  /// A link echo (port 15, channel 0, answered by the firmware's link layer) whose round trip
  /// is timed: `take_round_trips_ms()`.
  void send_echo();
  [[nodiscard]] std::vector<double> take_round_trips_ms();

  /// Parameters by full name ("group.name"), from the param TOC. nullopt / false with
  /// `error()` set: unknown name, read-only (the firmware does not answer), no reply.
  [[nodiscard]] std::optional<double> get_param(std::string_view name);
  bool set_param(std::string_view name, double value);

  [[nodiscard]] protocol::FirmwareProtocol protocol() const noexcept { return protocol_; }
  [[nodiscard]] const protocol::Toc& log_toc() const noexcept { return log_toc_; }
  [[nodiscard]] const protocol::Toc& param_toc() const noexcept { return param_toc_; }
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }
  [[nodiscard]] const protocol::TofReassembler::Counters& tof_counters() const noexcept {
    return tof_.counters();
  }
  [[nodiscard]] Link& link() noexcept { return link_; }

 private:
  struct Block {
    std::uint8_t id = 0;
    std::vector<std::pair<std::uint16_t, std::uint8_t>> vars;  // (TOC id, type sent)
    std::vector<float*> targets;
  };

  std::optional<protocol::CrtpPacket> request(
      const protocol::CrtpPacket& req,
      const std::function<bool(const protocol::CrtpPacket&)>& match);
  void dispatch(const protocol::CrtpPacket& p);
  bool fetch_toc(protocol::CrtpPort port, protocol::Toc* out);
  bool setup_log_blocks();
  void on_log_data(const protocol::CrtpPacket& p);

  Link& link_;
  Options options_;
  std::string error_;
  bool connected_ = false;
  protocol::FirmwareProtocol protocol_{};
  protocol::Toc log_toc_;
  protocol::Toc param_toc_;
  Counters counters_;
  protocol::TofReassembler tof_;
  protocol::Stamp24Unwrapper stamps_;
  protocol::ClockOffsetEstimator clock_;
  std::vector<protocol::TofFrameData> frames_;
  // The blocks' variables land here; telemetry is complete when block 1 arrives.
  struct Raw {
    float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;
    float roll = 0, pitch = 0, yaw = 0, vbat = 0, pm_state = 0, info = 0, mode = 0;
  } raw_;
  bool have_mode_ = false;
  std::vector<Block> blocks_;
  std::optional<CrazyflieTelemetry> telemetry_;
  std::uint32_t echo_tag_ = 0;
  std::vector<std::pair<std::uint32_t, std::chrono::steady_clock::time_point>> echoes_;
  std::vector<double> round_trips_ms_;
};

}  // namespace tofpilot::bridge
