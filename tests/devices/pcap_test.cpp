// usbmon pcap reading, gzip handling and replay, on captures built here.
#include <catch2/catch.hpp>

#include "devices/gzip_file.hpp"
#include "devices/usbmon_capture.hpp"
#include "report_builders.hpp"

using namespace deixis::devices;
using namespace deixis::testing;

namespace {

struct Record {
  std::uint64_t urb;
  char type;
  std::uint8_t xfer, ep, dev;
  std::int32_t status;
  Bytes setup;  // 8 bytes or empty
  Bytes data;
  std::uint32_t t_us;
};

// A pcap (linktype 220) built from the usbmon mmapped header layout.
Bytes make_pcap(const std::vector<Record>& recs, std::uint32_t linktype = 220) {
  Bytes f;
  put32(f, 0xa1b2c3d4u);
  put16(f, 2);
  put16(f, 4);
  put32(f, 0);
  put32(f, 0);
  put32(f, 262144);
  put32(f, linktype);
  for (const auto& r : recs) {
    Bytes h;
    put64(h, r.urb);
    h.push_back(static_cast<std::uint8_t>(r.type));
    h.push_back(r.xfer);
    h.push_back(r.ep);
    h.push_back(r.dev);
    put16(h, 1);                                 // bus
    h.push_back(r.setup.empty() ? '-' : 0);      // setup flag: 0 = present
    h.push_back(r.data.empty() ? '<' : 0);       // data flag
    put64(h, 1600000000);                        // ts_sec
    put32(h, r.t_us);                            // ts_usec
    put32(h, static_cast<std::uint32_t>(r.status));
    put32(h, static_cast<std::uint32_t>(r.data.size()));
    put32(h, static_cast<std::uint32_t>(r.data.size()));
    Bytes setup = r.setup;
    setup.resize(8, 0);
    h.insert(h.end(), setup.begin(), setup.end());
    put32(h, 0);
    put32(h, 0);
    put32(h, 0);
    put32(h, 0);
    REQUIRE(h.size() == 64);
    h.insert(h.end(), r.data.begin(), r.data.end());
    put32(f, 100);
    put32(f, r.t_us);
    put32(f, static_cast<std::uint32_t>(h.size()));
    put32(f, static_cast<std::uint32_t>(h.size()));
    f.insert(f.end(), h.begin(), h.end());
  }
  return f;
}

Bytes get_report_setup(std::uint8_t id) { return {0xa1, 0x01, id, 0x03, 0, 0, 64, 0}; }
Bytes set_report_setup(std::uint8_t id, std::uint8_t n) { return {0x21, 0x09, id, 0x03, 0, 0, n, 0}; }

std::vector<Record> sample_records() {
  const Bytes imu = imu_report({imu_slot(1), imu_slot(2), imu_slot(3)});
  Bytes ranges{0x01, 0x03, 0x02};
  ranges.resize(64, 0);
  const Bytes mode{0xff, 0x87, 0x06, 0x01, 0x01, 0x00, 0x02, 0x00, 0x00};
  Bytes serial{12, 3};
  for (char c : std::string("LHR-X")) {
    serial.push_back(static_cast<std::uint8_t>(c));
    serial.push_back(0);
  }
  return {
      {1, 'S', 2, 0x80, 7, 0, get_report_setup(0x10), {}, 10},
      {1, 'C', 2, 0x80, 7, -32, {}, {}, 11},  // stalled
      {2, 'S', 2, 0x80, 7, 0, get_report_setup(0x01), {}, 12},
      {2, 'C', 2, 0x80, 7, 0, {}, ranges, 13},
      {3, 'S', 1, 0x81, 7, -115, {}, {}, 14},
      {3, 'C', 1, 0x81, 7, 0, {}, imu, 15},
      {4, 'S', 2, 0x00, 7, 0, set_report_setup(0xff, 9), mode, 16},
      {4, 'C', 2, 0x00, 7, 0, {}, {}, 17},
      {5, 'C', 1, 0x81, 7, 0, {}, Bytes(70, 0x20), 18},  // longer than any HID report
      {6, 'S', 2, 0x80, 7, 0, {0x80, 0x06, 0x03, 0x03, 0x09, 0x04, 255, 0}, {}, 19},
      {6, 'C', 2, 0x80, 7, 0, {}, serial, 20},
      {7, 'C', 1, 0x83, 9, 0, {}, Bytes{0x25, 1, 2}, 21},
  };
}

}  // namespace

TEST_CASE("usbmon pcap: interrupt-IN completions become input reports, control transfers feature answers") {
  const Bytes pcap = make_pcap(sample_records());
  std::string error;
  auto cap = UsbmonCapture::from_bytes(view(pcap), error);
  REQUIRE(cap);
  CHECK(error.empty());
  CHECK(cap->records() == 12);
  REQUIRE(cap->devices().size() == 2);
  const CapturedDevice& d = cap->devices()[0];
  CHECK(d.devnum == 7);
  CHECK(d.oversized_reports == 1);
  CHECK(d.strings.at(3) == "LHR-X");
  REQUIRE(d.steps.size() == 2);
  CHECK(d.steps[0].kind == CapturedDevice::Step::input);
  CHECK(d.steps[0].report.size == 52);
  CHECK(d.steps[0].report.endpoint == 0x81);
  CHECK(d.steps[1].kind == CapturedDevice::Step::host_feature);
  CHECK(d.steps[1].report.bytes[1] == 0x87);

  ReplayHidDevice replay(d);
  CHECK(replay.info().serial == "LHR-X");
  HidReport r;
  CHECK(replay.get_feature(0x10, r) == HidStatus::no_answer);  // the stall
  CHECK(replay.get_feature(0x10, r) == HidStatus::no_answer);  // nothing more recorded
  REQUIRE(replay.get_feature(0x01, r) == HidStatus::ok);
  CHECK(r.bytes[1] == 0x03);
  int host_writes = 0;
  replay.on_host_feature = [&](ByteView) { ++host_writes; };
  REQUIRE(replay.read_input(r, 0) == HidStatus::ok);
  CHECK(r.bytes[0] == 0x20);
  CHECK(replay.read_input(r, 0) == HidStatus::end_of_stream);
  CHECK(host_writes == 1);

  const std::string usbdevs = "10462 8960 1 7 T2\n10462 8449 1 9 WM\nnot a line\n";
  std::string bad;
  const auto entries = parse_usbdevs(usbdevs, &bad);
  REQUIRE(entries.size() == 2);
  CHECK_THAT(bad, Catch::Contains("line 3"));
  cap->apply_usbdevs(entries);
  CHECK(cap->devices()[0].vendor_id == 0x28de);
  CHECK(cap->devices()[0].product_id == 0x2300);
  CHECK(cap->devices()[1].name == "WM");
}

TEST_CASE("gzip: trailing bytes after the member are ignored, concatenated members joined") {
  const Bytes pcap = make_pcap(sample_records());
  Bytes gz = gzip_compress(pcap);
  const std::size_t member = gz.size();
  for (std::uint8_t b : {0x00, 0x13, 0x37, 0xff, 0x00}) gz.push_back(b);
  GunzipResult g = gunzip(view(gz));
  REQUIRE(g.error.empty());
  CHECK(g.data == pcap);
  CHECK(g.members == 1);
  CHECK(g.trailing_bytes == 5);

  Bytes two = gzip_compress(Bytes{1, 2, 3});
  const Bytes second = gzip_compress(Bytes{4, 5});
  two.insert(two.end(), second.begin(), second.end());
  g = gunzip(view(two));
  REQUIRE(g.error.empty());
  CHECK(g.data == Bytes{1, 2, 3, 4, 5});
  CHECK(g.members == 2);

  Bytes cut(gz.begin(), gz.begin() + static_cast<std::ptrdiff_t>(member - 12));
  g = gunzip(view(cut));
  CHECK_THAT(g.error, Catch::Contains("truncated"));
  CHECK_THAT(gunzip(view(Bytes{1, 2, 3})).error, Catch::Contains("not a gzip"));
  g = gunzip(view(gzip_compress(Bytes(100000, 7))), 1000);
  CHECK_THAT(g.error, Catch::Contains("more than 1000"));
}

TEST_CASE("pcap errors name the record and the byte") {
  Bytes pcap = make_pcap(sample_records());
  std::string error;
  Bytes cut(pcap.begin(), pcap.end() - 10);
  CHECK_FALSE(UsbmonCapture::from_bytes(view(cut), error));
  CHECK_THAT(error, Catch::Contains("record 12") && Catch::Contains("truncated at byte"));
  CHECK_FALSE(UsbmonCapture::from_bytes(view(make_pcap({}, 1)), error));
  CHECK_THAT(error, Catch::Contains("linktype 1"));
  CHECK_FALSE(UsbmonCapture::from_bytes(view(Bytes(10, 0)), error));
  CHECK_THAT(error, Catch::Contains("shorter than a pcap header"));
  Bytes garbage(100, 0x42);
  CHECK_FALSE(UsbmonCapture::from_bytes(view(garbage), error));
  CHECK_THAT(error, Catch::Contains("not a pcap"));
  // A header claiming an absurd record length.
  Bytes huge = make_pcap({});
  put32(huge, 0);
  put32(huge, 0);
  put32(huge, 0x7fffffff);
  put32(huge, 0x7fffffff);
  CHECK_FALSE(UsbmonCapture::from_bytes(view(huge), error));
  CHECK_THAT(error, Catch::Contains("claims"));
}
