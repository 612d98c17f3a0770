// SPDX-License-Identifier: Apache-2.0
// UsbBus / UsbDevice on libusb-1.0: the only file that touches real USB. Not exercised in CI
// (no dongle there); the protocol above it is tested against a fake device.
#include <libusb-1.0/libusb.h>

#include "tofpilot/bridge/crazyradio.hpp"

namespace tofpilot::bridge {

namespace {

constexpr unsigned char kEpOut = 0x01;
constexpr unsigned char kEpIn = 0x81;
constexpr std::uint8_t kVendorOut = 0x40;  // host to device, vendor, device

std::string usb_error(int code) { return libusb_strerror(static_cast<libusb_error>(code)); }

class LibusbDevice final : public UsbDevice {
 public:
  LibusbDevice(libusb_device_handle* handle, std::uint16_t bcd, std::string where)
      : handle_(handle), bcd_(bcd), where_(std::move(where)) {}
  ~LibusbDevice() override {
    libusb_release_interface(handle_, 0);
    libusb_close(handle_);
  }
  LibusbDevice(const LibusbDevice&) = delete;
  LibusbDevice& operator=(const LibusbDevice&) = delete;

  bool vendor_out(std::uint8_t request, std::uint16_t value, std::uint16_t index,
                  std::span<const std::uint8_t> data) override {
    const int r = libusb_control_transfer(handle_, kVendorOut, request, value, index,
                                          const_cast<unsigned char*>(data.data()),
                                          static_cast<std::uint16_t>(data.size()), 1000);
    return r == static_cast<int>(data.size());
  }
  int bulk_out(std::span<const std::uint8_t> data, std::chrono::milliseconds timeout) override {
    int done = 0;
    const int r = libusb_bulk_transfer(handle_, kEpOut, const_cast<unsigned char*>(data.data()),
                                       static_cast<int>(data.size()), &done,
                                       static_cast<unsigned>(timeout.count()));
    return r == 0 ? done : -1;
  }
  int bulk_in(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) override {
    int done = 0;
    const int r =
        libusb_bulk_transfer(handle_, kEpIn, buffer.data(), static_cast<int>(buffer.size()), &done,
                             static_cast<unsigned>(timeout.count()));
    if (r == LIBUSB_ERROR_TIMEOUT) return 0;
    return r == 0 ? done : -1;
  }
  [[nodiscard]] std::uint16_t bcd_device() const override { return bcd_; }
  [[nodiscard]] std::string where() const override { return where_; }

 private:
  libusb_device_handle* handle_;
  std::uint16_t bcd_;
  std::string where_;
};

class LibusbBus final : public UsbBus {
 public:
  LibusbBus() {
    const int r = libusb_init(&context_);
    if (r != 0) throw LinkError("libusb: cannot start: " + usb_error(r));
  }
  ~LibusbBus() override { libusb_exit(context_); }
  LibusbBus(const LibusbBus&) = delete;
  LibusbBus& operator=(const LibusbBus&) = delete;

  std::size_t count() override {
    std::size_t n = 0;
    for_each_radio([&](libusb_device*, const libusb_device_descriptor&) {
      ++n;
      return false;
    });
    return n;
  }

  std::unique_ptr<UsbDevice> open(std::size_t index) override {
    std::unique_ptr<UsbDevice> out;
    std::string error = "Crazyradio " + std::to_string(index) + " not found";
    std::size_t i = 0;
    for_each_radio([&](libusb_device* dev, const libusb_device_descriptor& desc) {
      if (i++ != index) return false;
      const std::string where = "USB bus " + std::to_string(libusb_get_bus_number(dev)) +
                                " device " + std::to_string(libusb_get_device_address(dev));
      libusb_device_handle* h = nullptr;
      int r = libusb_open(dev, &h);
      if (r != 0) {
        error = "cannot open the Crazyradio at " + where + ": " + usb_error(r) +
                (r == LIBUSB_ERROR_ACCESS ? " (add the udev rule from bridge/README.md)" : "");
        return true;
      }
      libusb_set_configuration(h, 1);
      r = libusb_claim_interface(h, 0);
      if (r != 0) {
        libusb_close(h);
        error = "cannot claim the Crazyradio at " + where + ": " + usb_error(r) +
                (r == LIBUSB_ERROR_BUSY ? " (another program uses it)" : "");
        return true;
      }
      out = std::make_unique<LibusbDevice>(h, desc.bcdDevice, where);
      return true;
    });
    if (!out) throw LinkError(error);
    return out;
  }

 private:
  template <typename F>
  void for_each_radio(F&& f) {
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(context_, &list);
    for (ssize_t i = 0; i < n; ++i) {
      libusb_device_descriptor desc{};
      if (libusb_get_device_descriptor(list[i], &desc) != 0) continue;
      if (desc.idVendor != kCrazyradioVid || desc.idProduct != kCrazyradioPid) continue;
      if (f(list[i], desc)) break;
    }
    if (list != nullptr) libusb_free_device_list(list, 1);
  }

  libusb_context* context_ = nullptr;
};

}  // namespace

std::unique_ptr<UsbBus> make_libusb_bus() { return std::make_unique<LibusbBus>(); }

}  // namespace tofpilot::bridge
