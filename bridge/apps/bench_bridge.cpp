// SPDX-License-Identifier: Apache-2.0
// `tofpilot bench bridge`: the bridge's receive path over UDP on loopback. An emulated Crazyflie
// (emulator/) streams ToF frames on the app channel; the bridge's client reassembles them and
// publishes DepthFrame on DDS; a reader in the same process takes them. Measured: the bridge
// thread's CPU per CRTP packet, and the latency from the frame's last CRTP packet leaving the
// drone to the DDS sample, next to DDS alone (the same DepthFrame written and read) in the same
// run. Last line: `bridge: us per packet=<x> added latency p99 us=<n>`.
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "tofpilot/bridge/commands.hpp"
#include "tofpilot/bridge/crazyflie_client.hpp"
#include "tofpilot/dds/cli_options.hpp"
#include "tofpilot/dds/participant.hpp"
#include "tofpilot/emulator/emulated_crazyflie.hpp"
#include "tofpilot/host/error.hpp"
#include "tofpilot/host/exit_codes.hpp"

namespace tofpilot::bridge::cli {

namespace {

using Clock = std::chrono::steady_clock;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

struct BenchArgs {
  int frames = 2000;
  double period_ms = 1.0;  // between frames: 8 packets per frame
  dds::DdsCliOptions dds;
};

idl::DepthFrame frame(std::uint32_t k) {
  idl::DepthFrame f{};
  f.drone_id = 1;
  f.resolution = 8;
  f.seq = k;
  f.drone_stamp_ns = static_cast<std::uint64_t>(k + 1) * 1'000'000u;  // ms = index + 1
  for (std::size_t z = 0; z < 64; ++z) {
    f.distance_mm[z] = static_cast<std::int16_t>(300 + 11 * z + k % 97);
    f.status[z] = 5;
    f.nb_target[z] = 1;
  }
  return f;
}

/// The drone: an emulated Crazyflie on a UDP socket, answering until `streaming`, then sending
/// `frames` ToF frames and recording when each one's last packet left.
class FakeDrone {
 public:
  FakeDrone() : drone_(1, emulator::EmulatedCrazyflieConfig{}) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      throw Error("bench bridge: cannot bind a UDP socket on 127.0.0.1");
    }
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~FakeDrone() { ::close(fd_); }
  [[nodiscard]] std::uint16_t port() const { return port_; }

  /// Serves the connect sequence until `done`.
  void serve(const std::atomic<bool>& done) {
    std::vector<idl::Command> ignored;
    while (!done) {
      pollfd p{fd_, POLLIN, 0};
      ::poll(&p, 1, 5);
      for (;;) {
        std::array<std::uint8_t, 64> buf{};
        socklen_t len = sizeof peer_;
        const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), MSG_DONTWAIT,
                                     reinterpret_cast<sockaddr*>(&peer_), &len);
        if (n < 0) break;
        have_peer_ = true;
        if (auto d = protocol::decode_crtp({buf.data(), static_cast<std::size_t>(n)}); d.packet) {
          drone_.on_packet(*d.packet, static_cast<std::uint64_t>(now_ns()), &ignored);
        }
      }
      flush();
    }
  }
  /// Streams the frames, one every `period`; returns each frame's send time (last packet).
  std::vector<std::int64_t> stream(int frames, std::chrono::nanoseconds period) {
    std::vector<std::int64_t> sent(static_cast<std::size_t>(frames));
    auto next = Clock::now();
    for (int k = 0; k < frames; ++k) {
      std::this_thread::sleep_until(next);
      next += period;
      drone_.on_depth(frame(static_cast<std::uint32_t>(k)));
      flush();
      sent[static_cast<std::size_t>(k)] = now_ns();
    }
    return sent;
  }

 private:
  void flush() {
    for (const protocol::CrtpPacket& p : drone_.outbox()) {
      std::array<std::uint8_t, 1 + protocol::kCrtpMaxPayload> wire{};
      const std::size_t n = protocol::encode_crtp(p, wire);
      if (have_peer_) {
        ::sendto(fd_, wire.data(), n, 0, reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_);
      }
    }
    drone_.outbox().clear();
  }

  emulator::EmulatedCrazyflie drone_;
  int fd_ = -1;
  std::uint16_t port_ = 0;
  sockaddr_in peer_{};
  bool have_peer_ = false;
};

/// When each frame k (drone stamp k + 1 ms) first arrived on the DDS reader.
struct Arrivals {
  std::mutex mutex;
  std::vector<std::int64_t> at_ns;  // 0: not yet
  std::atomic<int> got{0};

  explicit Arrivals(int frames) : at_ns(static_cast<std::size_t>(frames), 0) {}
  void on(const idl::DepthFrame& f) {
    const auto k = static_cast<std::int64_t>(f.drone_stamp_ns / 1'000'000u) - 1;
    if (k < 0 || k >= static_cast<std::int64_t>(at_ns.size())) return;
    std::lock_guard<std::mutex> lock(mutex);
    auto& slot = at_ns[static_cast<std::size_t>(k)];
    if (slot == 0) {
      slot = now_ns();
      ++got;
    }
  }
  /// Arrival minus `sent` per frame that arrived, in us; then forgets every arrival.
  std::vector<double> latencies_us_and_reset(const std::vector<std::int64_t>& sent) {
    std::vector<double> us;
    std::lock_guard<std::mutex> lock(mutex);
    for (std::size_t k = 0; k < at_ns.size() && k < sent.size(); ++k) {
      if (at_ns[k] != 0) us.push_back(static_cast<double>(at_ns[k] - sent[k]) * 1e-3);
    }
    std::fill(at_ns.begin(), at_ns.end(), 0);
    got = 0;
    return us;
  }
};

/// What the bridge's receive path did while the drone streamed.
struct ReceiveRun {
  std::uint32_t frames_published = 0;
  std::uint64_t packets = 0;
  double cpu_s = 0.0;                 // this thread's CPU: the receive path
  std::vector<std::int64_t> sent_ns;  // when the drone sent each frame's last packet
};

/// The drone streams in its own thread; this one polls the client and publishes each frame,
/// as the bridge does, until every frame is out or the time runs out.
ReceiveRun receive_frames(const BenchArgs& a, FakeDrone& drone, CrazyflieClient& client,
                          const Link& link, dds::Writer<idl::DepthFrame>& writer,
                          const Arrivals& arrivals) {
  ReceiveRun r;
  std::thread streamer([&] {
    r.sent_ns = drone.stream(
        a.frames, std::chrono::nanoseconds(static_cast<std::int64_t>(a.period_ms * 1e6)));
  });
  const std::uint64_t packets_before = link.counters().packets_received;
  const double cpu0 = thread_cpu_s();
  const auto end =
      Clock::now() + std::chrono::duration<double>(a.frames * a.period_ms * 1e-3 + 2.0);
  while (Clock::now() < end && arrivals.got < a.frames) {
    client.poll(std::chrono::milliseconds(2));
    for (const protocol::TofFrameData& f : client.take_frames()) {
      idl::DepthFrame d{};
      d.drone_id = 1;
      d.resolution = f.resolution;
      d.seq = ++r.frames_published;
      d.drone_stamp_ns = static_cast<std::uint64_t>(f.drone_ms) * 1'000'000u;
      d.host_stamp_ns = static_cast<std::uint64_t>(now_ns());
      d.distance_mm = f.distance_mm;
      d.status = f.status;
      d.nb_target = f.nb_target;
      writer.write(d);
    }
    if (r.frames_published >= static_cast<std::uint32_t>(a.frames)) break;
  }
  r.cpu_s = thread_cpu_s() - cpu0;
  r.packets = link.counters().packets_received - packets_before;
  streamer.join();
  return r;
}

/// The baseline in the same run: DDS alone, one frame written and waited for at a time.
std::vector<double> dds_alone_us(int frames, dds::Writer<idl::DepthFrame>& writer,
                                 Arrivals& arrivals) {
  std::vector<double> us;
  for (int k = 0; k < std::min(frames, 1000); ++k) {
    const std::int64_t t0 = now_ns();
    writer.write(frame(static_cast<std::uint32_t>(k)));
    const auto wait_end = Clock::now() + std::chrono::milliseconds(200);
    while (arrivals.got <= k && Clock::now() < wait_end) std::this_thread::yield();
    std::lock_guard<std::mutex> lock(arrivals.mutex);
    if (arrivals.at_ns[static_cast<std::size_t>(k)] != 0) {
      us.push_back(static_cast<double>(arrivals.at_ns[static_cast<std::size_t>(k)] - t0) * 1e-3);
    }
  }
  return us;
}

void print_report(const BenchArgs& a, const FakeDrone& drone, const ReceiveRun& r,
                  const protocol::TofReassembler::Counters& tof,
                  const std::vector<double>& bridge_us, const std::vector<double>& dds_us) {
  const double us_per_packet =
      r.packets == 0 ? 0.0 : r.cpu_s * 1e6 / static_cast<double>(r.packets);
  const double p50 = percentile(bridge_us, 0.5), p99 = percentile(bridge_us, 0.99);
  const double d50 = percentile(dds_us, 0.5), d99 = percentile(dds_us, 0.99);
  char line[512];
  std::snprintf(line, sizeof line,
                "bridge bench: %d ToF frames (%llu app-channel packets) over udp://127.0.0.1:%u, "
                "%s; frames reassembled %llu, lost %llu, bad chunks %llu\n",
                a.frames, static_cast<unsigned long long>(r.packets), drone.port(),
                a.dds.describe().c_str(), static_cast<unsigned long long>(tof.frames),
                static_cast<unsigned long long>(tof.frames_lost),
                static_cast<unsigned long long>(tof.chunks_bad));
  std::cout << line;
  std::snprintf(line, sizeof line,
                "receive path CPU: %.2f us per packet (%.0f us per 1,000 packets)\n", us_per_packet,
                us_per_packet * 1000.0);
  std::cout << line;
  std::snprintf(line, sizeof line,
                "last CRTP packet -> DDS sample: p50 %.0f us, p99 %.0f us (%zu frames); DDS "
                "alone: p50 %.0f us, p99 %.0f us (%zu); bridge/DDS p99 ratio %.2f\n",
                p50, p99, bridge_us.size(), d50, d99, dds_us.size(), d99 > 0 ? p99 / d99 : 0.0);
  std::cout << line;
  std::snprintf(line, sizeof line, "bridge: us per packet=%.2f added latency p99 us=%.0f\n",
                us_per_packet, p99);
  std::cout << line;
}

int run_bench_bridge(const BenchArgs& a) {
  try {
    Arrivals arrivals(a.frames);  // outlives the reader that fills it
    auto participant = dds::Participant::create(a.dds.participant_config("tofpilot bench bridge"));
    auto writer = participant->create_writer<idl::DepthFrame>();
    auto reader = participant->create_reader<idl::DepthFrame>();
    reader->on_sample([&](const idl::DepthFrame& f) { arrivals.on(f); });
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (writer->status().matched == 0 && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }

    FakeDrone drone;
    LinkUri uri;
    uri.kind = LinkUri::Kind::kUdp;
    uri.host = "127.0.0.1";
    uri.port = drone.port();
    auto link = open_udp_link(uri);
    CrazyflieClient client(*link, CrazyflieClient::Options{});
    std::atomic<bool> connected{false};
    std::thread server([&] { drone.serve(connected); });
    const bool ok = client.connect();
    connected = true;
    server.join();
    if (!ok) {
      std::cerr << "error: bench bridge: the emulated drone did not connect: " << client.error()
                << "\n";
      return host::kExitRuntime;
    }
    const ReceiveRun run = receive_frames(a, drone, client, *link, *writer, arrivals);
    // Wait (bounded) for the last samples, then DDS alone in the same run.
    const auto settle = Clock::now() + std::chrono::seconds(2);
    while (arrivals.got < static_cast<int>(run.frames_published) && Clock::now() < settle) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const std::vector<double> bridge_us = arrivals.latencies_us_and_reset(run.sent_ns);
    const std::vector<double> dds_us = dds_alone_us(a.frames, *writer, arrivals);
    print_report(a, drone, run, client.tof_counters(), bridge_us, dds_us);
    reader.reset();
    writer.reset();
    participant.reset();
    return bridge_us.size() == static_cast<std::size_t>(a.frames) ? host::kExitOk
                                                                  : host::kExitRuntime;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return host::kExitRuntime;
  }
}

}  // namespace

void add_bridge_bench(CLI::App& app, int* exit_code) {
  CLI::App* bench = app.get_subcommand("bench");
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = bench->add_subcommand(
      "bridge",
      "The bridge's receive path over UDP on loopback: an emulated Crazyflie streams ToF frames "
      "(8 app-channel packets each), the bridge's client reassembles them and publishes "
      "DepthFrame on DDS. Reports the bridge thread's CPU per CRTP packet and the latency from a "
      "frame's last packet to the DDS sample, next to DDS alone in the same run. Last line: "
      "`bridge: us per packet=<x> added latency p99 us=<n>`. Exits 1 if a frame was lost.");
  cmd->add_option("--frames", a->frames, "ToF frames streamed")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  cmd->add_option("--period-ms", a->period_ms, "Between frames")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  dds::add_dds_options(cmd, &a->dds);
  cmd->callback([a, exit_code] { *exit_code = run_bench_bridge(*a); });
}

}  // namespace tofpilot::bridge::cli
