// Hostile capture files (issue 15): gzip bombs stop at the limit while
// streaming, a pcap read in pieces equals the pcap read whole, a recording
// whose serial is not UTF-8 is refused (and `devices replay --json` exits 2
// instead of aborting), a libsurvive log cut mid-line is reported truncated,
// directories are named as such. Errors are asserted by their text.
#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <sys/wait.h>
#include <zlib.h>

#include "devices/capture_summary.hpp"
#include "devices/glove.hpp"
#include "devices/gzip_file.hpp"
#include "devices/libsurvive_log.hpp"
#include "devices/raw_recording.hpp"
#include "devices/usbmon_capture.hpp"
#include "io/file_io.hpp"

using namespace deixis;
using namespace deixis::devices;
using Bytes = std::vector<std::uint8_t>;

namespace {

std::string temp_path(const std::string& name) { return std::string(DEIXIS_BINARY_DIR) + "/tests/devices-hostile-" + name; }

void write(const std::string& path, const Bytes& b) { REQUIRE(write_file_atomically(path, b.data(), b.size())); }
void write(const std::string& path, const std::string& s) { REQUIRE(write_file_atomically(path, s)); }

ByteView view(const Bytes& b) { return ByteView{b.data(), b.size()}; }

// `prefix` then `zeros` zero bytes, gzipped in 1 MiB steps (a bomb: about 1000:1).
Bytes gzip_of(const Bytes& prefix, std::size_t zeros) {
  z_stream zs{};
  REQUIRE(deflateInit2(&zs, 9, Z_DEFLATED, 16 + MAX_WBITS, 9, Z_DEFAULT_STRATEGY) == Z_OK);
  Bytes out;
  std::vector<std::uint8_t> buf(1 << 16);
  const Bytes zero(1 << 20, 0);
  auto pump = [&](const std::uint8_t* data, std::size_t n, int flush) {
    zs.next_in = const_cast<Bytef*>(data);
    zs.avail_in = static_cast<uInt>(n);
    do {
      zs.next_out = buf.data();
      zs.avail_out = static_cast<uInt>(buf.size());
      deflate(&zs, flush);
      out.insert(out.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(buf.size() - zs.avail_out));
    } while (zs.avail_out == 0);
  };
  pump(prefix.data(), prefix.size(), Z_NO_FLUSH);
  for (std::size_t left = zeros; left > 0;) {
    const std::size_t n = std::min(left, zero.size());
    pump(zero.data(), n, Z_NO_FLUSH);
    left -= n;
  }
  pump(nullptr, 0, Z_FINISH);
  deflateEnd(&zs);
  return out;
}

Bytes pcap_header() {
  Bytes h = {0xd4, 0xc3, 0xb2, 0xa1, 2, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff, 0, 0, 220, 0, 0, 0};
  return h;
}

void put32(Bytes& b, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}

// A usbmon (linktype 220) pcap of `n` interrupt-IN completions from bus 1 device `dev`.
Bytes small_pcap(int n, std::uint8_t dev = 3) {
  Bytes f = pcap_header();
  for (int i = 0; i < n; ++i) {
    const std::size_t data_len = static_cast<std::size_t>(1 + i % 60);
    Bytes rec(64, 0);
    rec[0] = static_cast<std::uint8_t>(i);
    rec[8] = 'C';
    rec[9] = 1;
    rec[10] = 0x81;
    rec[11] = dev;
    rec[12] = 1;
    rec[36] = static_cast<std::uint8_t>(data_len);
    for (std::size_t k = 0; k < data_len; ++k) rec.push_back(static_cast<std::uint8_t>(0x20 + k + static_cast<std::size_t>(i)));
    put32(f, static_cast<std::uint32_t>(i));
    put32(f, 0);
    put32(f, static_cast<std::uint32_t>(rec.size()));
    put32(f, static_cast<std::uint32_t>(rec.size()));
    f.insert(f.end(), rec.begin(), rec.end());
  }
  return f;
}

struct Event {
  std::uint64_t urb = 0, time_us = 0;
  Bytes data;
  bool operator==(const Event& o) const { return urb == o.urb && time_us == o.time_us && data == o.data; }
};

struct Run {
  int status = -1;
  std::string out;
};
Run run(const std::string& args) {
  const std::string cmd = std::string(DEIXIS_BINARY_DIR) + "/cli/deixis " + args + " 2>&1";
  Run r;
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// A raw HID recording with `serial` and one input report.
Bytes recording_with_serial(const std::string& serial) {
  Bytes f = {'D', 'X', 'H', 'I', 'D', 'R', 'E', 'C', 1, 0, 0, 0, 0xde, 0x28, 0x00, 0x23};
  f.push_back(static_cast<std::uint8_t>(serial.size()));
  f.push_back(0);
  f.insert(f.end(), serial.begin(), serial.end());
  for (int k = 0; k < 8; ++k) f.push_back(0);
  f.push_back(0);
  f.push_back(2);
  f.push_back(0x20);
  f.push_back(0);
  return f;
}

}  // namespace

TEST_CASE("gzip: a bomb stops at the limit, handed out in 64 KiB pieces", "[devices][hostile]") {
  const Bytes bomb = gzip_of({}, std::size_t(64) << 20);  // 64 MiB of zeros in about 64 KB
  CHECK(bomb.size() < 100000);
  std::size_t largest = 0, total = 0;
  const GunzipResult r = gunzip_stream(view(bomb), std::size_t(16) << 20, [&](ByteView piece) {
    largest = std::max(largest, piece.size);
    total += piece.size;
    return true;
  });
  INFO(r.error);
  CHECK(r.error.rfind("gzip stream inflates to more than 16777216 bytes (the limit; stopped at compressed byte ", 0) == 0);
  CHECK(total <= std::size_t(16) << 20);
  CHECK(total > (std::size_t(16) << 20) - (std::size_t(1) << 16));
  CHECK(largest == std::size_t(1) << 16);
  // gunzip() into memory: the same limit, no data handed back.
  const GunzipResult held = gunzip(view(bomb), std::size_t(16) << 20);
  CHECK(held.error == r.error);
  CHECK(held.data.empty());
  // Within the limit it is all there.
  const GunzipResult whole = gunzip(view(bomb), std::size_t(64) << 20);
  CHECK(whole.error.empty());
  CHECK(whole.data.size() == std::size_t(64) << 20);
}

TEST_CASE("captures: a bomb of zeros is refused from its head, a pcap-shaped bomb at the limit", "[devices][hostile]") {
  const std::string zeros = temp_path("zeros.gz");
  write(zeros, gzip_of({}, std::size_t(64) << 20));
  const GunzipResult head = read_head_maybe_gzip(zeros, 4096);
  CHECK(head.error.empty());
  CHECK(head.stopped);
  CHECK(head.data.size() == 4096);
  CHECK(head.out_bytes <= std::size_t(1) << 16);  // one piece inflated, not 64 MiB
  CHECK(summarise_capture(zeros).error == zeros + " is neither a usbmon pcap capture nor a deixis raw HID recording");

  // A valid pcap header, then zeros: empty records, accepted one by one while streaming.
  const std::string shaped = temp_path("pcap-bomb.pcap.gz");
  write(shaped, gzip_of(pcap_header(), std::size_t(64) << 20));
  std::string error;
  CHECK_FALSE(UsbmonCapture::load(shaped, error, std::size_t(16) << 20));
  CHECK(error.rfind(shaped + ": gzip stream inflates to more than 16777216 bytes (the limit", 0) == 0);
  auto all = UsbmonCapture::load(shaped, error);
  REQUIRE(all);
  CHECK(all->records() == (std::size_t(64) << 20) / 16);
  CHECK(all->devices().empty());
}

TEST_CASE("pcap: read in pieces of any size, it gives what it gives read whole", "[devices][hostile]") {
  const Bytes pcap = small_pcap(40);
  std::vector<Event> whole;
  const PcapSummary s = parse_usbmon_pcap(view(pcap), [&](const UsbmonEvent& e) {
    whole.push_back({e.urb_id, e.time_us, Bytes(e.data.data, e.data.data + e.data.size)});
  });
  REQUIRE(s.error.empty());
  REQUIRE(whole.size() == 40);
  for (std::size_t piece : {std::size_t(1), std::size_t(7), std::size_t(16), std::size_t(23), std::size_t(64),
                            std::size_t(81), std::size_t(1000)}) {
    std::vector<Event> streamed;
    UsbmonPcapStream stream([&](const UsbmonEvent& e) {
      streamed.push_back({e.urb_id, e.time_us, Bytes(e.data.data, e.data.data + e.data.size)});
    });
    for (std::size_t o = 0; o < pcap.size(); o += piece)
      REQUIRE(stream.feed(ByteView{pcap.data() + o, std::min(piece, pcap.size() - o)}));
    INFO("pieces of " << piece);
    CHECK(stream.finish().error.empty());
    CHECK(stream.summary().records == 40);
    CHECK(streamed == whole);
    // Cut short: the same error as the whole buffer's, at the same byte.
    const Bytes cut(pcap.begin(), pcap.end() - 5);
    UsbmonPcapStream cut_stream([](const UsbmonEvent&) {});
    for (std::size_t o = 0; o < cut.size(); o += piece)
      cut_stream.feed(ByteView{cut.data() + o, std::min(piece, cut.size() - o)});
    CHECK(cut_stream.finish().error == parse_usbmon_pcap(view(cut), [](const UsbmonEvent&) {}).error);
  }
  CHECK_THAT(parse_usbmon_pcap(view(Bytes(pcap.begin(), pcap.end() - 5)), [](const UsbmonEvent&) {}).error,
             Catch::Equals("record 40: truncated at byte " + std::to_string(pcap.size() - 104) +
                           " (104 bytes announced, 99 left)"));
}

TEST_CASE("raw recordings: a serial that is not UTF-8 text is refused, and replay --json says so", "[devices][hostile]") {
  RawRecordingHeader h;
  std::string bad = parse_raw_recording(view(recording_with_serial("LHR-\xff\xfe")), h, [](const RawRecord&) {});
  CHECK(bad == "serial 'LHR-\\xff\\xfe' is not UTF-8 text (byte 22)");
  bad = parse_raw_recording(view(recording_with_serial("LHR\x1b[2J")), h, [](const RawRecord&) {});
  CHECK(bad == "serial 'LHR\\x1b[2J' has a control byte (byte 21)");
  CHECK(parse_raw_recording(view(recording_with_serial("\xc0\xaf")), h, [](const RawRecord&) {}) ==
        "serial '\\xc0\\xaf' is not UTF-8 text (byte 18)");  // an overlong '/'
  // UTF-8 that is text is kept as it is.
  CHECK(parse_raw_recording(view(recording_with_serial("G\xc3\xbcnther-1")), h, [](const RawRecord&) {}).empty());
  CHECK(h.serial == "G\xc3\xbcnther-1");

  const std::string rec = temp_path("bad-serial.rec");
  write(rec, recording_with_serial("LHR-\xff\xfe"));
  const Run r = run("devices replay --json " + rec);
  CHECK(r.status == 2);
  CHECK(r.out == "deixis devices replay: " + rec + ": serial 'LHR-\\xff\\xfe' is not UTF-8 text (byte 22)\n");
  const std::string good = temp_path("utf8-serial.rec");
  write(good, recording_with_serial("G\xc3\xbcnther-1"));
  const Run ok = run("devices replay --json " + good);
  CHECK(ok.status == 0);
  CHECK_THAT(ok.out, Catch::Contains("\"serial\": \"G\xc3\xbcnther-1\""));
}

TEST_CASE("libsurvive logs: cut mid-line is truncated; codenames are printable", "[devices][hostile]") {
  std::string log;
  for (int i = 0; i < 50; ++i) log += "0." + std::to_string(100 + i) + " WM0 W 0 " + std::to_string(i % 20) + " 1234567 1\n";
  LibsurviveLog out;
  REQUIRE(parse_libsurvive_log(log, out).empty());
  CHECK(out.devices.size() == 1);
  CHECK(out.devices[0].sweeps.size() == 50);
  const std::string cut = log.substr(0, log.size() - 4);  // "... 12345" of the last line
  CHECK(parse_libsurvive_log(cut, out) == "line 50: the log ends in the middle of a line (truncated)");
  CHECK(parse_libsurvive_log("0.1 W\xffM0 W 0 1 2 3\n", out) == "line 1: device name 'W\\xffM0' is not printable ASCII");

  const std::string path = temp_path("cut.rec");
  write(path, cut);
  Run r = run("devices replay " + path);
  CHECK(r.status == 2);
  CHECK(r.out == "deixis devices replay: " + path + ": line 50: the log ends in the middle of a line (truncated)\n");
  // Gzipped and cut: the inflater finds it.
  Bytes gz = gzip_of(Bytes(log.begin(), log.end()), 0);
  gz.resize(gz.size() - 10);
  const std::string gz_path = temp_path("cut.rec.gz");
  write(gz_path, gz);
  r = run("devices replay " + gz_path);
  CHECK(r.status == 2);
  CHECK_THAT(r.out, Catch::StartsWith("deixis devices replay: " + gz_path + ": gzip member 1 is truncated"));
}

TEST_CASE("captures: a directory is named as one; replay leaves nothing behind", "[devices][hostile]") {
  const std::string dir = temp_path("dir.pcap");
  ::mkdir(dir.c_str(), 0755);
  CHECK(summarise_capture(dir).error == dir + ": is a directory, not a file");
  std::string error;
  CHECK_FALSE(UsbmonCapture::load(dir, error));
  CHECK(error == dir + ": is a directory, not a file");
  RecordingHidDevice rec;
  CHECK(rec.load(dir) == dir + ": is a directory, not a file");
  const Run r = run("devices replay --json " + dir);
  CHECK(r.status == 2);
  CHECK(r.out == "deixis devices replay: " + dir + ": is a directory, not a file\n");
}

TEST_CASE("glove-frame files: the header is exact, names in messages printable", "[devices][hostile]") {
  GloveFile out;
  std::string error;
  CHECK_FALSE(parse_glove_frames("deixis-glove-frames 1 right extra\n", out, error));
  CHECK(error == "line 1: unexpected 'extra' after the header");
  CHECK_FALSE(parse_glove_frames("deixis-glove-frames 1 \x1b[2J\n", out, error));
  CHECK(error == "line 1: hand must be 'right' or 'left', not '\\x1b[2J'");
  // A version that does not fit an int is not read as a smaller one.
  CHECK_FALSE(parse_glove_frames("deixis-glove-frames 4294967297 right\n", out, error));
  CHECK(error == "line 1: expected header 'deixis-glove-frames 1 right|left'");
}

TEST_CASE("replay --poses: a hostile capture exits 2 and leaves the existing pose file as it was", "[devices][hostile]") {
  // The stations come from a fixture's libsurvive configuration, read at run time.
  const std::string stations = std::string(DEIXIS_SHARED_DIR) + "/fixtures/vive/tracker-cal-attempt.pcap.gz.json";
  struct stat st {};
  if (::stat(stations.c_str(), &st) != 0) {
    WARN("no " << stations << ": the --poses half of this test is skipped");
    return;
  }
  const std::string poses = temp_path("poses.csv");
  const std::string before = "an earlier pose file that must survive\n";
  const std::string bad_serial = temp_path("poses-bad-serial.rec");
  write(bad_serial, recording_with_serial("LHR-\xff\xfe"));
  Bytes cut = small_pcap(5);
  cut.resize(cut.size() - 3);
  const std::string truncated = temp_path("poses-cut.pcap");
  write(truncated, cut);
  for (const auto& [capture, message] :
       {std::pair<std::string, std::string>{bad_serial, ": serial 'LHR-\\xff\\xfe' is not UTF-8 text (byte 22)"},
        {truncated, ": record 5: truncated at byte "}}) {
    write(poses, before);
    const Run r = run("devices replay --poses " + poses + " --stations " + stations + " " + capture);
    INFO(r.out);
    CHECK(r.status == 2);
    CHECK_THAT(r.out, Catch::StartsWith("deixis devices replay: " + capture + message));
    std::string text;
    REQUIRE(read_file(poses, text));
    CHECK(text == before);
  }
}
