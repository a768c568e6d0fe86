#include "reconnecting_device.hpp"

#include <thread>

namespace deixis::devices {

ReconnectingHidDevice::ReconnectingHidDevice(DeviceOpener opener, std::function<void(const std::string&)> on_event,
                                             std::chrono::milliseconds retry_interval)
    : opener_(std::move(opener)), on_event_(std::move(on_event)), retry_interval_(retry_interval) {}

bool ReconnectingHidDevice::try_open() {
  if (device_) return true;
  next_attempt_ = std::chrono::steady_clock::now() + retry_interval_;
  std::string description;
  device_ = opener_ ? opener_(description) : nullptr;
  if (!device_) return false;
  info_ = device_->info();
  if (opens_++ > 0) ++reconnects_;
  if (on_event_) on_event_((reconnects_ ? "re-opened " : "opened ") + description);
  return true;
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
  const HidStatus s = device_->get_feature(id, out);
  if (s == HidStatus::disconnected) drop("device unplugged");
  return s;
}

HidStatus ReconnectingHidDevice::send_feature(ByteView r) {
  if (!device_ && !try_open()) return HidStatus::disconnected;
  const HidStatus s = device_->send_feature(r);
  if (s == HidStatus::disconnected) drop("device unplugged");
  return s;
}

}  // namespace deixis::devices
