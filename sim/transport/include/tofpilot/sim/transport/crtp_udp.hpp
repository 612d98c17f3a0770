// SPDX-License-Identifier: Apache-2.0
// `tofpilot sim serve --crtp-udp PORT`: every simulated drone i is an emulated Crazyflie on
// 127.0.0.1:PORT+i, one raw CRTP packet per datagram (crtp.md §14), so the bridge flies it
// exactly as it flies a SITL or a real drone. The simulator still takes its drones off itself
// (as the paper's on-board app does); everything else comes over CRTP.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <set>
#include <stdexcept>
#include <vector>

#include <netinet/in.h>

#include "tofpilot/emulator/emulated_crazyflie.hpp"
#include "tofpilot/host/error.hpp"
#include "tofpilot/sim/controller.hpp"

namespace tofpilot::sim {

/// A port that cannot be bound (in use, privileged); the message names it.
class CrtpUdpError : public Error {
 public:
  using Error::Error;
};

struct CrtpUdpOptions {
  std::uint16_t base_port = 19850;
  std::uint16_t first_drone_id = 1;
  int drones = 1;
  bool takeoff = true;
  float takeoff_height_m = 0.6f;
  emulator::EmulatedCrazyflieConfig firmware{};
};

class CrtpUdpController final : public Controller {
 public:
  /// @throws CrtpUdpError when a port cannot be bound.
  explicit CrtpUdpController(const CrtpUdpOptions& options);
  ~CrtpUdpController() override;
  CrtpUdpController(const CrtpUdpController&) = delete;
  CrtpUdpController& operator=(const CrtpUdpController&) = delete;

  void exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                std::vector<idl::Command>* commands) override;
  /// After the run: keeps the emulated drones answering and sending their last state for
  /// `duration` (the final "landed" would otherwise never leave: the run ends on it).
  void flush(std::chrono::milliseconds duration);

  struct Counters {
    std::uint64_t datagrams_in = 0;
    std::uint64_t datagrams_out = 0;
    std::uint64_t bad_datagrams = 0;  ///< empty or longer than 31 bytes
    std::uint64_t commands_applied = 0;
  };
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }
  [[nodiscard]] const emulator::EmulatedCrazyflie& drone(int i) const {
    return *drones_[static_cast<std::size_t>(i)];
  }

 private:
  struct Endpoint {
    int fd = -1;
    bool have_peer = false;
    sockaddr_in peer{};
  };
  CrtpUdpOptions options_;
  std::vector<std::unique_ptr<emulator::EmulatedCrazyflie>> drones_;
  std::vector<Endpoint> endpoints_;
  std::set<std::uint16_t> took_off_;
  std::uint64_t last_now_ns_ = 0;
  Counters counters_;
};

}  // namespace tofpilot::sim
