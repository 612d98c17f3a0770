// SPDX-License-Identifier: Apache-2.0
// The firmware side of a Crazyflie at the CRTP level (../shared/docs/crtp.md), wrapped around a
// simulated drone: version queries, log and parameter TOCs (v2), log blocks (create, append,
// start v1/v2, stop, delete, reset; 26-byte and 16-block limits) sending data on their period
// with 24-bit ms stamps, parameter read/write (no reply for read-only ones), hover setpoints
// (type 10, legacy 5 with the firmware's yaw negation, stop), notify-setpoint-stop and the
// high-level commander's priority rule, take-off/land, the supervisor's emergency stop, the
// link watchdog (1 s of silence deletes every log block) and ToF frames on the app channel in
// our framing. Packets in, packets and engine commands out: no sockets here (sim/apps has them).
// The commander watchdog itself is the drone model's (0.5 s level out, 2 s motors off, locked).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tofpilot/idl/messages.hpp"
#include "tofpilot/protocol/crazyflie_protocol.hpp"
#include "tofpilot/protocol/crtp.hpp"
#include "tofpilot/protocol/tof_framing.hpp"

namespace tofpilot::emulator {

struct EmulatedCrazyflieConfig {
  std::uint8_t protocol_version = 12;  ///< what the platform port reports (7-12 supported)
  std::string firmware = "tofpilot-sim";
  /// Delete every log block after this long without a packet from the host (radio.isConnected;
  /// crtp.md §7). 0 = never (like the SITL firmware).
  std::uint64_t link_timeout_ns = 1'000'000'000;
  bool stream_tof = true;  ///< initial value of param tofpilot.streamTof
};

class EmulatedCrazyflie {
 public:
  struct Counters {
    std::uint64_t packets_in = 0;
    std::uint64_t packets_out = 0;
    std::uint64_t unknown = 0;  ///< ports/channels/commands this firmware does not handle
    std::uint64_t setpoints = 0;
    std::uint64_t hl_rejected = 0;    ///< high-level commands refused while CRTP setpoints rule
    std::uint64_t link_timeouts = 0;  ///< log blocks deleted by the link watchdog
    std::uint64_t tof_frames = 0;
  };

  EmulatedCrazyflie(std::uint16_t drone_id, EmulatedCrazyflieConfig config);

  /// A packet from the host at drone time `now_ns`. Replies go to the outbox, engine commands
  /// (setpoints, take-off, land, stop) to `commands`.
  void on_packet(const protocol::CrtpPacket& packet, std::uint64_t now_ns,
                 std::vector<idl::Command>* commands);
  /// The drone's latest state estimate (what the log variables read). After a stop setpoint cut
  /// the motors in the air, the model's stop is released once the drone is on the floor (the
  /// firmware does not lock on a stop setpoint): that release goes to `commands`.
  void on_state(const idl::DroneState& state, std::vector<idl::Command>* commands = nullptr);
  /// A new ToF frame: sent on the app channel if tofpilot.streamTof is set.
  void on_depth(const idl::DepthFrame& frame);
  /// Runs the log blocks and the link watchdog up to `now_ns`.
  void tick(std::uint64_t now_ns);
  /// Packets to send to the host, in order; the caller sends and clears them.
  [[nodiscard]] std::vector<protocol::CrtpPacket>& outbox() noexcept { return outbox_; }
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::size_t active_log_blocks() const noexcept;
  [[nodiscard]] const protocol::Toc& log_toc() const noexcept { return log_toc_; }
  [[nodiscard]] const protocol::Toc& param_toc() const noexcept { return param_toc_; }
  /// A parameter's current value by full name (tests).
  [[nodiscard]] std::optional<double> param(std::string_view full_name) const;

 private:
  struct Block {
    bool exists = false;
    bool running = false;
    std::uint64_t period_ns = 0;
    std::uint64_t next_ns = 0;
    std::vector<protocol::LogOp> ops;
  };

  void send(const protocol::CrtpPacket& p);
  void on_platform(const protocol::CrtpPacket& p);
  void on_toc(const protocol::CrtpPacket& p, const protocol::Toc& toc, bool is_log);
  void on_log_control(const protocol::CrtpPacket& p);
  void on_param(const protocol::CrtpPacket& p);
  [[nodiscard]] double param_value(std::uint16_t id) const noexcept;
  void on_setpoint(const protocol::CrtpPacket& p, std::uint64_t now_ns,
                   std::vector<idl::Command>* commands);
  void on_high_level(const protocol::CrtpPacket& p, std::uint64_t now_ns,
                     std::vector<idl::Command>* commands);
  void emergency_stop(std::uint64_t now_ns, std::vector<idl::Command>* commands);
  [[nodiscard]] double log_value(std::uint16_t var_id) const noexcept;
  [[nodiscard]] idl::Command command(idl::CommandMode mode, std::uint64_t now_ns) const;
  [[nodiscard]] std::size_t ops_in_use() const noexcept;

  std::uint16_t drone_id_;
  EmulatedCrazyflieConfig config_;
  protocol::Toc log_toc_;
  protocol::Toc param_toc_;
  std::vector<double> params_;
  std::array<Block, 256> blocks_{};
  idl::DroneState state_{};
  bool release_after_fall_ = false;  // a stop setpoint (not an emergency stop) cut the motors
  bool crtp_priority_ = false;       // CRTP setpoints hold the commander: high-level is refused
  bool locked_ = false;              // after an emergency stop: nothing until reboot
  std::optional<std::uint64_t> last_heard_ns_;
  std::uint8_t tof_seq_ = 0;
  std::vector<protocol::CrtpPacket> outbox_;
  Counters counters_;
};

}  // namespace tofpilot::emulator
