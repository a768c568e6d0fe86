#include "hidapi_device.hpp"

#include <cwchar>
#include <mutex>
#include <thread>

#include <hidapi.h>

namespace deixis::devices {

namespace {

bool ensure_hid_init(std::string* error) {
  static std::once_flag once;
  static int rc = 0;
  std::call_once(once, [] { rc = hid_init(); });
  if (rc != 0 && error) *error = "hidapi initialisation failed";
  return rc == 0;
}

std::string narrow(const wchar_t* w) {
  std::string s;
  if (!w) return s;
  for (; *w; ++w) s.push_back(*w >= 0x20 && *w < 0x7f ? static_cast<char>(*w) : '?');
  return s;
}

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

}  // namespace

std::vector<HidDeviceInfo> enumerate_hid(std::uint16_t vid, std::uint16_t pid, std::string* error) {
  std::vector<HidDeviceInfo> out;
  if (!ensure_hid_init(error)) return out;
  hid_device_info* list = hid_enumerate(vid, pid);
  for (hid_device_info* d = list; d; d = d->next) {
    HidDeviceInfo i;
    i.vendor_id = d->vendor_id;
    i.product_id = d->product_id;
    i.serial = narrow(d->serial_number);
    i.manufacturer = narrow(d->manufacturer_string);
    i.product = narrow(d->product_string);
    i.path = d->path ? d->path : "";
    i.interface_number = d->interface_number;
    out.push_back(std::move(i));
  }
  hid_free_enumeration(list);
  return out;
}

std::unique_ptr<HidapiDevice> HidapiDevice::open(const HidDeviceInfo& info, std::string& error) {
  if (!ensure_hid_init(&error)) return nullptr;
  hid_device* h = hid_open_path(info.path.c_str());
  if (!h) {
    error = "cannot open HID device " + info.path + " (permissions? see udev rules in devices/README.md)";
    return nullptr;
  }
  return std::unique_ptr<HidapiDevice>(new HidapiDevice(h, info));
}

HidapiDevice::~HidapiDevice() {
  if (handle_) hid_close(handle_);
}

HidStatus HidapiDevice::read_input(HidReport& out, int timeout_ms) {
  const int n = hid_read_timeout(handle_, out.bytes.data(), out.bytes.size(), timeout_ms);
  if (n < 0) return HidStatus::disconnected;
  if (n == 0) return HidStatus::timeout;
  out.size = static_cast<std::size_t>(n);
  out.time_ns = now_ns();
  out.endpoint = 0;
  return HidStatus::ok;
}

HidStatus HidapiDevice::get_feature(std::uint8_t id, HidReport& out) {
  unsigned char buf[65] = {id};
  const int n = hid_get_feature_report(handle_, buf, sizeof(buf));
  if (n <= 0) return HidStatus::no_answer;  // hidapi cannot tell a stall from other errors
  const std::size_t size = static_cast<std::size_t>(n) > out.bytes.size() ? out.bytes.size() : static_cast<std::size_t>(n);
  for (std::size_t i = 0; i < size; ++i) out.bytes[i] = buf[i];
  out.size = size;
  out.time_ns = now_ns();
  return HidStatus::ok;
}

HidStatus HidapiDevice::send_feature(ByteView r) {
  if (r.size == 0) return HidStatus::error;
  return hid_send_feature_report(handle_, r.data, r.size) < 0 ? HidStatus::error : HidStatus::ok;
}

ReconnectingHidDevice::ReconnectingHidDevice(std::uint16_t vid, std::uint16_t pid, std::string serial,
                                             std::function<void(const std::string&)> on_event)
    : vendor_id_(vid), product_id_(pid), serial_(std::move(serial)), on_event_(std::move(on_event)) {
  info_.vendor_id = vid;
  info_.product_id = pid;
  info_.serial = serial_;
}

bool ReconnectingHidDevice::try_open() {
  if (device_) return true;
  next_attempt_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  std::string error;
  for (const auto& i : enumerate_hid(vendor_id_, product_id_, &error)) {
    if (!serial_.empty() && i.serial != serial_) continue;
    device_ = HidapiDevice::open(i, error);
    if (device_) {
      info_ = device_->info();
      if (on_event_) on_event_("opened " + info_.path + (info_.serial.empty() ? "" : " serial " + info_.serial));
      return true;
    }
  }
  return false;
}

void ReconnectingHidDevice::drop(const char* why) {
  device_.reset();
  if (on_event_) on_event_(std::string(why) + "; will re-open when it returns");
}

HidStatus ReconnectingHidDevice::read_input(HidReport& out, int timeout_ms) {
  if (!device_) {
    if (std::chrono::steady_clock::now() < next_attempt_ || !try_open()) {
      if (timeout_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms < 100 ? timeout_ms : 100));
      return HidStatus::disconnected;
    }
  }
  const HidStatus s = device_->read_input(out, timeout_ms);
  if (s == HidStatus::disconnected) drop("device unplugged");
  return s;
}

HidStatus ReconnectingHidDevice::get_feature(std::uint8_t id, HidReport& out) {
  if (!device_ && !try_open()) return HidStatus::disconnected;
  return device_->get_feature(id, out);
}

HidStatus ReconnectingHidDevice::send_feature(ByteView r) {
  if (!device_ && !try_open()) return HidStatus::disconnected;
  const HidStatus s = device_->send_feature(r);
  if (s == HidStatus::error) drop("device stopped answering");
  return s;
}

}  // namespace deixis::devices
