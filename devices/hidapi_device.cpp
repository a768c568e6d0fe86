#include "hidapi_device.hpp"

#include <cwchar>
#include <mutex>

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

DeviceOpener hidapi_opener(std::uint16_t vid, std::uint16_t pid, std::string serial) {
  return [vid, pid, serial](std::string& description) -> std::unique_ptr<HidDevice> {
    std::string error;
    for (const auto& i : enumerate_hid(vid, pid, &error)) {
      if (!serial.empty() && i.serial != serial) continue;
      if (auto d = HidapiDevice::open(i, error)) {
        description = i.path + (i.serial.empty() ? "" : " serial " + i.serial);
        return d;
      }
    }
    description = error;
    return nullptr;
  };
}

}  // namespace deixis::devices
