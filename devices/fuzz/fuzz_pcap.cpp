// usbmon pcap reading (gzip or plain) and the whole replay path behind it.
#include <algorithm>
#include <cstdlib>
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
  // Streamed in pieces (their size from the input), the walk must see the same
  // records and end with the same error as the whole buffer's.
  std::size_t whole_events = 0, piece_events = 0;
  const PcapSummary whole = parse_usbmon_pcap(bytes, [&](const UsbmonEvent&) { ++whole_events; });
  UsbmonPcapStream stream([&](const UsbmonEvent&) { ++piece_events; });
  const std::size_t piece = 1 + (size > 0 ? data[size - 1] : 0u) * 7u;
  for (std::size_t o = 0; o < bytes.size; o += piece)
    if (!stream.feed(bytes.sub(o, std::min(piece, bytes.size - o)))) break;
  const PcapSummary& pieces = stream.finish();
  if (pieces.error != whole.error || pieces.records != whole.records || piece_events != whole_events) std::abort();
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
