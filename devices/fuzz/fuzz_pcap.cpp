// usbmon pcap reading (gzip or plain) and the whole replay path behind it.
#include <string>

#include "devices/gzip_file.hpp"
#include "devices/usbmon_capture.hpp"
#include "devices/vive_driver.hpp"

using namespace deixis::devices;

namespace {
struct NullSink final : ViveEventSink {};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ByteView bytes{data, size};
  GunzipResult g;
  if (is_gzip(bytes)) {
    g = gunzip(bytes, 1u << 22);
    if (!g.error.empty()) return 0;
    bytes = ByteView{g.data.data(), g.data.size()};
  }
  std::string error;
  auto capture = UsbmonCapture::from_bytes(bytes, error);
  if (!capture) return 0;
  NullSink sink;
  for (const auto& d : capture->devices()) {
    ReplayHidDevice replay(d);
    ViveDriver driver(replay);
    (void)driver.initialise(4);
    replay.on_host_feature = [&driver](ByteView s) { driver.on_host_feature(s); };
    HidReport r;
    while (replay.read_input(r, 0) == HidStatus::ok) driver.handle_input(r, sink);
  }
  return 0;
}
