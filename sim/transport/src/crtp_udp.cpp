// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/transport/crtp_udp.hpp"

#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <string>
#include <thread>

#include <arpa/inet.h>
#include <sys/socket.h>

namespace tofpilot::sim {

CrtpUdpController::CrtpUdpController(const CrtpUdpOptions& options) : options_(options) {
  for (int i = 0; i < options.drones; ++i) {
    const auto id = static_cast<std::uint16_t>(options.first_drone_id + i);
    drones_.push_back(std::make_unique<emulator::EmulatedCrazyflie>(id, options.firmware));
    Endpoint e;
    e.fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    const int port = options.base_port + i;
    if (e.fd < 0 || port > 65535) {
      throw CrtpUdpError("--crtp-udp: no socket for drone " + std::to_string(id) + " on port " +
                         std::to_string(port) + ": " + std::strerror(errno));
    }
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // loopback only
    if (::bind(e.fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const int err = errno;
      ::close(e.fd);
      throw CrtpUdpError("--crtp-udp: cannot bind 127.0.0.1:" + std::to_string(port) +
                         " for drone " + std::to_string(id) + ": " + std::strerror(err) +
                         (err == EADDRINUSE ? " (another simulator or SITL runs there?)" : ""));
    }
    endpoints_.push_back(e);
  }
}

CrtpUdpController::~CrtpUdpController() {
  for (const Endpoint& e : endpoints_) ::close(e.fd);
}

void CrtpUdpController::flush(std::chrono::milliseconds duration) {
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t t0 = last_now_ns_;
  std::vector<idl::Command> ignored;  // the run is over: nothing moves any more
  while (std::chrono::steady_clock::now() - start < duration) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const auto elapsed = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::steady_clock::now() - start);
    exchange(t0 + static_cast<std::uint64_t>(elapsed.count()), {}, &ignored);
  }
}

void CrtpUdpController::exchange(std::uint64_t now_ns, std::span<const DroneUplink> uplinks,
                                 std::vector<idl::Command>* commands) {
  last_now_ns_ = now_ns;
  for (const DroneUplink& up : uplinks) {
    const int i = up.drone_id - options_.first_drone_id;
    if (i < 0 || i >= static_cast<int>(drones_.size())) continue;
    emulator::EmulatedCrazyflie& d = *drones_[static_cast<std::size_t>(i)];
    if (up.state) {
      d.on_state(*up.state, commands);
      // The paper's app takes off by itself once the drone is up and running.
      if (options_.takeoff && up.state->flight_mode == idl::FlightMode::kLanded &&
          took_off_.insert(up.drone_id).second) {
        idl::Command c{};
        c.drone_id = up.drone_id;
        c.mode = idl::CommandMode::kTakeOff;
        c.source_id = idl::command_source::kSimulator;
        c.stamp_ns = now_ns;
        c.z_m = options_.takeoff_height_m;
        commands->push_back(c);
      }
    }
    if (up.depth) d.on_depth(*up.depth);
  }
  for (std::size_t i = 0; i < endpoints_.size(); ++i) {
    Endpoint& e = endpoints_[i];
    emulator::EmulatedCrazyflie& d = *drones_[i];
    for (int n = 0; n < 256; ++n) {  // bounded: a flood cannot stall the simulation
      std::array<std::uint8_t, 64> buf{};
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t got = ::recvfrom(e.fd, buf.data(), buf.size(), MSG_TRUNC,
                                     reinterpret_cast<sockaddr*>(&from), &len);
      if (got < 0) break;
      ++counters_.datagrams_in;
      e.peer = from;  // the host that spoke last gets the downlink
      e.have_peer = true;
      const auto size = static_cast<std::size_t>(got);
      const protocol::CrtpDecoded p =
          protocol::decode_crtp({buf.data(), std::min(size, buf.size())});
      if (size > buf.size() || !p.packet) {
        ++counters_.bad_datagrams;
        continue;
      }
      const std::size_t before = commands->size();
      d.on_packet(*p.packet, now_ns, commands);
      counters_.commands_applied += commands->size() - before;
    }
    d.tick(now_ns);
    auto& out = d.outbox();
    if (e.have_peer) {
      for (const protocol::CrtpPacket& p : out) {
        std::array<std::uint8_t, 1 + protocol::kCrtpMaxPayload> wire{};
        const std::size_t n = protocol::encode_crtp(p, wire);
        if (::sendto(e.fd, wire.data(), n, 0, reinterpret_cast<const sockaddr*>(&e.peer),
                     sizeof e.peer) == static_cast<ssize_t>(n)) {
          ++counters_.datagrams_out;
        }
      }
    }
    out.clear();  // nobody connected yet: a real radio would drop it too
  }
}

}  // namespace tofpilot::sim
