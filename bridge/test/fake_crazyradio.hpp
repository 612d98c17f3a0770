// SPDX-License-Identifier: Apache-2.0
// A fake Crazyradio PA (the USB device) and the Crazyflies "in the air" it talks to, each with
// the nRF51 side of the radio link: acks, idle null acks, safelink (uplink duplicates dropped,
// downlink resent until the host moves on), and deterministic loss of uplink packets or acks.
// Written from crtp.md §12-13 for the RadioLink tests.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <tuple>
#include <vector>

#include "tofpilot/bridge/crazyradio.hpp"

namespace tofpilot::bridge::testing {

using Bytes = std::vector<std::uint8_t>;

/// The radio side of one Crazyflie.
class FakeNrf51 {
 public:
  /// Every uplink packet the firmware accepted (after safelink's duplicate filter).
  std::vector<Bytes> accepted;
  /// Packets the firmware wants to send down, in order.
  std::deque<Bytes> downlink;
  /// Loss, decided per radio exchange n (0, 1, ...): the uplink never arrives / the ack is lost.
  std::function<bool(std::uint64_t)> lose_uplink = [](std::uint64_t) { return false; };
  std::function<bool(std::uint64_t)> lose_ack = [](std::uint64_t) { return false; };
  std::uint64_t exchanges = 0;
  std::uint64_t duplicates_dropped = 0;
  bool safelink = false;

  /// One over-the-air exchange; the ack payload, or nullopt if no ack reaches the dongle.
  std::optional<Bytes> air(const Bytes& packet) {
    const std::uint64_t n = exchanges++;
    if (lose_uplink(n)) return std::nullopt;
    std::optional<Bytes> reply = handle(packet);
    if (lose_ack(n)) return std::nullopt;  // the firmware acted, the host does not know
    return reply;
  }

 private:
  Bytes handle(const Bytes& packet) {
    if (packet.size() == 3 && packet[0] == 0xFF && packet[1] == 0x05 && packet[2] == 0x01) {
      safelink = true;  // reset both toggles; the next uplink carries up = 0, downlink down = 1
      last_up_ = true;
      down_ = true;
      pending_.reset();
      return packet;
    }
    const bool is_null = (packet[0] & 0xF3) == 0xF3;
    if (!safelink) {
      if (!is_null) accepted.push_back(packet);
      if (downlink.empty()) return {0xF3};
      Bytes d = downlink.front();
      downlink.pop_front();
      return d;
    }
    const bool up = (packet[0] & 0x08) != 0;
    const bool host_down = (packet[0] & 0x04) != 0;
    if (pending_ && host_down != down_) {  // the host has the pending packet: next one
      pending_.reset();
      down_ = !down_;
    }
    if (up == last_up_) {
      ++duplicates_dropped;
    } else {
      last_up_ = up;
      if (!is_null) accepted.push_back(packet);
    }
    if (!pending_) {
      if (downlink.empty()) {
        pending_ = Bytes{0xF3};
      } else {
        pending_ = downlink.front();
        downlink.pop_front();
      }
    }
    Bytes out = *pending_;
    out[0] = static_cast<std::uint8_t>((out[0] & 0xFB) | (down_ ? 0x04 : 0));
    return out;
  }

  bool last_up_ = true;
  bool down_ = true;
  std::optional<Bytes> pending_;
};

/// The air: Crazyflies by (channel, data rate, address).
struct FakeAir {
  std::map<std::tuple<std::uint8_t, std::uint16_t, std::uint64_t>, FakeNrf51*> drones;
  std::mutex mutex;
};

struct VendorRequest {
  std::uint8_t request;
  std::uint16_t value;
  Bytes data;
};

class FakeCrazyradio final : public UsbDevice {
 public:
  explicit FakeCrazyradio(FakeAir* air) : air_(air) {}
  std::vector<VendorRequest>* log = nullptr;  ///< if set, every vendor request lands here
  bool fail_transfers = false;                ///< the dongle was unplugged

  bool vendor_out(std::uint8_t request, std::uint16_t value, std::uint16_t,
                  std::span<const std::uint8_t> data) override {
    if (fail_transfers) return false;
    if (log) log->push_back({request, value, Bytes(data.begin(), data.end())});
    switch (request) {
      case Crazyradio::kSetChannel: channel_ = static_cast<std::uint8_t>(value); break;
      case Crazyradio::kSetDataRate: rate_ = value; break;
      case Crazyradio::kSetAddress:
        address_ = 0;
        for (std::uint8_t b : data) address_ = (address_ << 8) | b;
        break;
      default: break;
    }
    return true;
  }
  int bulk_out(std::span<const std::uint8_t> data, std::chrono::milliseconds) override {
    if (fail_transfers) return -1;
    std::lock_guard<std::mutex> lock(air_->mutex);
    const auto it = air_->drones.find({channel_, rate_, address_});
    reply_.reset();
    if (it != air_->drones.end()) reply_ = it->second->air(Bytes(data.begin(), data.end()));
    return static_cast<int>(data.size());
  }
  int bulk_in(std::span<std::uint8_t> buffer, std::chrono::milliseconds) override {
    if (fail_transfers) return -1;
    if (!reply_) {
      buffer[0] = 0x30;  // not acked after 3 retries
      return 1;
    }
    buffer[0] = 0x01;  // acked, no retries
    const std::size_t n = std::min(reply_->size(), buffer.size() - 1);
    std::copy_n(reply_->begin(), n, buffer.begin() + 1);
    return static_cast<int>(1 + n);
  }
  [[nodiscard]] std::uint16_t bcd_device() const override { return 0x0099; }
  [[nodiscard]] std::string where() const override { return "fake USB bus 0 device 1"; }

 private:
  FakeAir* air_;
  std::uint8_t channel_ = 2;
  std::uint16_t rate_ = 2;
  std::uint64_t address_ = 0xE7E7E7E7E7;
  std::optional<Bytes> reply_;
};

/// A bus with `count` fake dongles into one air.
class FakeUsbBus final : public UsbBus {
 public:
  FakeUsbBus(FakeAir* air, std::size_t count, std::vector<VendorRequest>* log = nullptr)
      : air_(air), count_(count), log_(log) {}
  std::size_t count() override { return count_; }
  std::unique_ptr<UsbDevice> open(std::size_t index) override {
    if (index >= count_) throw LinkError("fake: no dongle " + std::to_string(index));
    ++opened;
    auto d = std::make_unique<FakeCrazyradio>(air_);
    d->log = log_;
    return d;
  }
  int opened = 0;

 private:
  FakeAir* air_;
  std::size_t count_;
  std::vector<VendorRequest>* log_;
};

}  // namespace tofpilot::bridge::testing
