// A HidDevice driven by a script, for tests: input reports (or disconnects)
// in order, feature answers per report id, and a log of what the host sent.
// Owns its script; not thread-safe.
#pragma once

#include <deque>
#include <map>
#include <vector>

#include "hid_device.hpp"

namespace deixis::devices {

class ScriptedHidDevice final : public HidDevice {
 public:
  explicit ScriptedHidDevice(HidDeviceInfo info = {}) : info_(std::move(info)) {}

  /// Queues an input report.
  void push_input(ByteView report, std::uint64_t time_ns = 0) {
    Step s;
    s.report.assign(report);
    s.report.time_ns = time_ns;
    steps_.push_back(s);
  }
  /// Queues a disconnect: the read that reaches it returns `disconnected`, and so do all later calls.
  void push_disconnect() {
    Step s;
    s.disconnect = true;
    steps_.push_back(s);
  }
  /// Queues an answer to GET_REPORT(feature, report[0]); an empty view queues a stall.
  void push_feature_answer(std::uint8_t id, ByteView report) {
    HidReport r;
    r.assign(report);
    answers_[id].push_back(r);
  }

  HidStatus read_input(HidReport& out, int) override {
    if (gone_) return HidStatus::disconnected;
    if (steps_.empty()) return HidStatus::timeout;
    const Step s = steps_.front();
    steps_.pop_front();
    if (s.disconnect) {
      gone_ = true;
      return HidStatus::disconnected;
    }
    out = s.report;
    return HidStatus::ok;
  }
  HidStatus get_feature(std::uint8_t id, HidReport& out) override {
    if (gone_) return HidStatus::disconnected;
    auto it = answers_.find(id);
    if (it == answers_.end() || it->second.empty()) return HidStatus::no_answer;
    out = it->second.front();
    it->second.pop_front();
    return out.size == 0 ? HidStatus::no_answer : HidStatus::ok;
  }
  HidStatus send_feature(ByteView report) override {
    if (gone_) return HidStatus::disconnected;
    sent_.emplace_back(report.data, report.data + report.size);
    return HidStatus::ok;
  }
  const HidDeviceInfo& info() const override { return info_; }

  const std::vector<std::vector<std::uint8_t>>& sent() const { return sent_; }
  bool empty() const { return steps_.empty(); }

 private:
  struct Step {
    HidReport report;
    bool disconnect = false;
  };
  HidDeviceInfo info_;
  std::deque<Step> steps_;
  std::map<std::uint8_t, std::deque<HidReport>> answers_;
  std::vector<std::vector<std::uint8_t>> sent_;
  bool gone_ = false;
};

}  // namespace deixis::devices
