#include "capture_devices.hpp"

#include <algorithm>

#include "gzip_file.hpp"
#include "io/file_io.hpp"

namespace deixis::devices {

Result<std::unique_ptr<CaptureDevices>> CaptureDevices::open(const std::string& path) {
  Result<std::unique_ptr<CaptureDevices>> out;
  // A raw recording is held whole (kMaxHeldBytes); a pcap streams.
  GunzipResult head = read_head_maybe_gzip(path, 8);
  if (!head.error.empty()) {
    out.status = Status::error(head.error);
    return out;
  }
  auto c = std::unique_ptr<CaptureDevices>(new CaptureDevices());
  if (head.data.size() >= 8 && std::equal(head.data.begin(), head.data.begin() + 8, "DXHIDREC")) {
    GunzipResult file = read_maybe_gzip(path);
    if (!file.error.empty()) {
      out.status = Status::error(file.error);
      return out;
    }
    c->recording_ = std::make_unique<RecordingHidDevice>();
    if (std::string e = c->recording_->load_bytes(std::move(file.data)); !e.empty()) {
      out.status = Status::error(path + ": " + e);
      return out;
    }
    c->devices_.push_back(c->recording_.get());
    out.value = std::move(c);
    return out;
  }
  std::string error;
  c->capture_ = UsbmonCapture::load(path, error);
  if (!c->capture_) {
    out.status = Status::error(error);
    return out;
  }
  // The companion file is optional: without it devices have no vid/pid names.
  if (std::string usbdevs; deixis::read_file(path + ".usbdevs", usbdevs, std::size_t(1) << 20)) {
    std::string bad;
    c->capture_->apply_usbdevs(parse_usbdevs(usbdevs, &bad));
  }
  for (const CapturedDevice& d : c->capture_->devices()) {
    if (d.steps.empty()) continue;
    c->replays_.push_back(std::make_unique<ReplayHidDevice>(d));
    c->devices_.push_back(c->replays_.back().get());
  }
  if (c->devices_.empty()) {
    out.status = Status::error(path + ": no device sent anything in this capture");
    return out;
  }
  out.value = std::move(c);
  return out;
}

void CaptureDevices::on_host_feature(std::size_t i, std::function<void(ByteView)> f) {
  if (recording_) {
    recording_->on_host_feature = std::move(f);
    return;
  }
  replays_[i]->on_host_feature = std::move(f);
}

}  // namespace deixis::devices
