// SPDX-License-Identifier: Apache-2.0
// The Crazyradio PA over USB (crtp.md §12-13): vendor requests on EP0, one radio packet per
// bulk OUT on EP 0x01, the ack (status byte + payload) on bulk IN 0x81. `UsbDevice` is the
// seam: libusb in production, a fake device in the tests. `RadioLink` is a Link over a shared
// dongle: safelink, retries, polling with null packets, several drones per dongle.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>

#include "tofpilot/bridge/link.hpp"

namespace tofpilot::bridge {

inline constexpr std::uint16_t kCrazyradioVid = 0x1915;
inline constexpr std::uint16_t kCrazyradioPid = 0x7777;

/// One opened USB device (the Crazyradio's endpoints).
class UsbDevice {
 public:
  virtual ~UsbDevice() = default;
  /// Vendor request, host to device (bmRequestType 0x40). False on a transfer error.
  virtual bool vendor_out(std::uint8_t request, std::uint16_t value, std::uint16_t index,
                          std::span<const std::uint8_t> data) = 0;
  /// Bulk OUT on EP 0x01; bytes written, or -1 on error.
  virtual int bulk_out(std::span<const std::uint8_t> data, std::chrono::milliseconds timeout) = 0;
  /// Bulk IN on EP 0x81; bytes read, 0 on timeout, -1 on error.
  virtual int bulk_in(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) = 0;
  /// bcdDevice: the dongle's firmware version (major.minor in the two bytes).
  [[nodiscard]] virtual std::uint16_t bcd_device() const = 0;
  /// Where it is ("bus 1 device 7"), for messages.
  [[nodiscard]] virtual std::string where() const = 0;
};

/// The Crazyradios on this machine.
class UsbBus {
 public:
  virtual ~UsbBus() = default;
  /// How many Crazyradio PAs (VID 0x1915, PID 0x7777) are plugged in.
  [[nodiscard]] virtual std::size_t count() = 0;
  /// Opens the `index`-th one. @throws LinkError (not there, no permission, busy).
  [[nodiscard]] virtual std::unique_ptr<UsbDevice> open(std::size_t index) = 0;
};

/// libusb-1.0. @throws LinkError if libusb cannot start.
[[nodiscard]] std::unique_ptr<UsbBus> make_libusb_bus();

/// The result of one radio exchange: did the drone ack, and what came back with the ack.
struct RadioAck {
  bool acked = false;
  bool power_detector = false;
  std::uint8_t retries = 0;  ///< status bits 7..4
  std::uint8_t size = 0;     ///< ack payload bytes (0-32)
  std::array<std::uint8_t, 32> payload{};
};

/// The dongle's protocol. Not thread-safe by itself: `RadioLink`s sharing one lock `mutex()`.
class Crazyradio {
 public:
  explicit Crazyradio(std::unique_ptr<UsbDevice> device);
  /// Channel, data rate and address; only what differs from the last call is sent. False on a
  /// USB error.
  bool tune(std::uint8_t channel, DataRate rate, std::uint64_t address);
  /// Sets the dongle's defaults for a link: 0 dBm, 3 retries, ack wait sized for 32 bytes, acks.
  bool set_defaults();
  /// Sends one radio packet (1-32 bytes) and reads its ack; nullopt on a USB error.
  std::optional<RadioAck> exchange(std::span<const std::uint8_t> packet);
  [[nodiscard]] std::mutex& mutex() noexcept { return mutex_; }
  [[nodiscard]] UsbDevice& device() noexcept { return *device_; }

  // bRequest codes (crtp.md §12).
  static constexpr std::uint8_t kSetChannel = 0x01;
  static constexpr std::uint8_t kSetAddress = 0x02;
  static constexpr std::uint8_t kSetDataRate = 0x03;
  static constexpr std::uint8_t kSetPower = 0x04;
  static constexpr std::uint8_t kSetArd = 0x05;
  static constexpr std::uint8_t kSetArc = 0x06;
  static constexpr std::uint8_t kAckEnable = 0x10;

 private:
  std::unique_ptr<UsbDevice> device_;
  std::mutex mutex_;
  std::optional<std::uint8_t> channel_;
  std::optional<DataRate> rate_;
  std::optional<std::uint64_t> address_;
};

/// A Link to one Crazyflie through a (possibly shared) Crazyradio.
class RadioLink final : public Link {
 public:
  struct Options {
    /// Extra sends of a packet the dongle could not deliver (safe with safelink only:
    /// without it a lost ack would duplicate the packet).
    int resend_unacked = 3;
    /// Safelink handshake attempts per try (crtp.md §13: up to 10).
    int safelink_attempts = 10;
    /// Empty acks in a row after which polling slows down to one per `idle_poll`.
    int busy_polls = 10;
    std::chrono::milliseconds idle_poll{2};
  };
  RadioLink(std::shared_ptr<Crazyradio> radio, const LinkUri& uri, Options options);
  RadioLink(std::shared_ptr<Crazyradio> radio, const LinkUri& uri)
      : RadioLink(std::move(radio), uri, Options{}) {}

  void send(const protocol::CrtpPacket& packet) override;
  std::optional<protocol::CrtpPacket> receive(std::chrono::milliseconds timeout) override;
  [[nodiscard]] LinkCounters counters() const override;
  [[nodiscard]] const LinkUri& uri() const override { return uri_; }
  [[nodiscard]] std::optional<Clock::time_point> last_heard() const override;
  /// True once the safelink handshake succeeded (always false with safelink=0).
  [[nodiscard]] bool safelink_active() const;

 private:
  // Each with the radio's mutex held.
  bool exchange_locked(std::span<const std::uint8_t> wire, bool is_null);
  void take_ack_locked(const RadioAck& ack);
  void try_safelink_locked();

  std::shared_ptr<Crazyradio> radio_;
  LinkUri uri_;
  Options options_;
  mutable std::mutex state_mutex_;  // what another thread may read: counters, last heard
  LinkCounters counters_;
  std::optional<Clock::time_point> last_heard_;
  std::deque<protocol::CrtpPacket> rx_;
  bool safelink_ = false;
  bool up_bit_ = false;
  bool down_bit_ = false;
  std::optional<Clock::time_point> last_safelink_try_;
  int empty_acks_ = 0;
};

/// Dongles opened once and shared by every link to them (drones on one radio).
class RadioPool {
 public:
  explicit RadioPool(std::unique_ptr<UsbBus> bus) : bus_(std::move(bus)) {}
  /// A link for a radio:// URI, opening its dongle on first use.
  /// @throws LinkError ("no Crazyradio PA found (USB 1915:7777)", "only 1 Crazyradio", ...).
  [[nodiscard]] std::unique_ptr<Link> open(const LinkUri& uri,
                                           RadioLink::Options options = RadioLink::Options{});

 private:
  std::unique_ptr<UsbBus> bus_;
  std::mutex mutex_;
  std::array<std::shared_ptr<Crazyradio>, 16> radios_{};
};

/// Opens any link by URI; radio:// links come from `radios` (nullptr: "no radio support").
/// @throws LinkError with the URI and the reason.
[[nodiscard]] std::unique_ptr<Link> open_link(std::string_view uri, RadioPool* radios);

}  // namespace tofpilot::bridge
