// Writes starting corpora for the fuzz targets: small synthetic inputs built
// here (no bytes from any capture), plus, when a shared fixtures folder is
// given, reports cut from the captures at run time (never committed).
//   deixis_fuzz_seeds OUT_DIR [SHARED_DIR]
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <zlib.h>

#include "devices/gzip_file.hpp"
#include "devices/fuzz/light_events.hpp"
#include "devices/usbmon_capture.hpp"
#include "tests/devices/lighthouse_synth.hpp"

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

namespace {

Bytes operator+(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void put(const fs::path& dir, const std::string& name, const Bytes& b) {
  fs::create_directories(dir);
  std::FILE* f = std::fopen((dir / name).c_str(), "wb");
  if (!f) return;
  std::fwrite(b.data(), 1, b.size(), f);
  std::fclose(f);
}

Bytes text_bytes(const std::string& t) { return Bytes(t.begin(), t.end()); }

// Fuzzer framing: [n][n bytes] per report.
Bytes frame(const std::vector<Bytes>& reports) {
  Bytes out;
  for (const auto& r : reports) {
    out.push_back(static_cast<std::uint8_t>(r.size()));
    out.insert(out.end(), r.begin(), r.end());
  }
  return out;
}

void le16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
void le32(Bytes& b, std::uint32_t v) {
  le16(b, static_cast<std::uint16_t>(v));
  le16(b, static_cast<std::uint16_t>(v >> 16));
}

Bytes imu_report(std::uint8_t first_seq, std::uint32_t first_ticks) {
  Bytes r{0x20};
  for (int i = 0; i < 3; ++i) {
    le16(r, 10); le16(r, static_cast<std::uint16_t>(-20)); le16(r, 4096);
    le16(r, 1); le16(r, 2); le16(r, 3);
    le32(r, first_ticks + 192000u * static_cast<std::uint32_t>(i));
    r.push_back(static_cast<std::uint8_t>(first_seq + i));
  }
  return r;
}

Bytes zlib(const std::string& s) {
  uLongf n = compressBound(s.size());
  Bytes out(n);
  compress(out.data(), &n, reinterpret_cast<const Bytef*>(s.data()), s.size());
  out.resize(n);
  return out;
}

void synthetic(const fs::path& out) {
  put(out / "vive_imu", "ring", frame({{0x01, 0x03, 0x02}, imu_report(10, 1000), imu_report(12, 385000)}));

  const std::string json =
      R"({"model_number":"Synthetic","device_serial_number":"LHR-0","device_class":"generic_tracker",)"
      R"("lighthouse_config":{"modelPoints":[[0,0,0.1],[0,0.1,0]],"modelNormals":[[0,0,1],[0,1,0]],"channelMap":[1,0]},)"
      R"("imu":{"acc_scale":[1,1,1],"acc_bias":[0,0,0],"gyro_scale":[1,1,1],"gyro_bias":[0,0,0]}})";
  const Bytes z = zlib(json);
  std::vector<Bytes> chunks;
  for (std::size_t o = 0; o < z.size(); o += 62) {
    const std::size_t n = std::min<std::size_t>(62, z.size() - o);
    Bytes c{0x11, static_cast<std::uint8_t>(n)};
    c.insert(c.end(), z.begin() + static_cast<std::ptrdiff_t>(o), z.begin() + static_cast<std::ptrdiff_t>(o + n));
    chunks.push_back(c);
  }
  chunks.push_back({0x11, 0x00});
  put(out / "vive_config", "chunks", frame(chunks));
  put(out / "vive_config", "json", Bytes(json.begin(), json.end()));
  const std::string gen1 =
      R"({"device_class":"hmd","trackref_from_imu":[0,0,-1,0,0.01,-0.005,0.05],"trackref_from_head":[0,-1,0,0,0,0,-0.02],)"
      R"("lighthouse_config":{"modelPoints":[[0,0,0.1]],"modelNormals":[[0,0,1]]}})";
  put(out / "vive_config", "json_first_generation", Bytes(gen1.begin(), gen1.end()));

  // Event grammar: one IMU event; flag grammar: IMU flag then an input block.
  Bytes m1{0x10, 15, 0x20, 0xe8, 0x40};
  for (int i = 0; i < 12; ++i) m1.push_back(static_cast<std::uint8_t>(i));
  m1.resize(29, 0);
  Bytes r23{0x23};
  r23.insert(r23.end(), m1.begin(), m1.end());
  Bytes m2{0x10, 17, 0x21, 0xa0, 0x41};
  for (int i = 0; i < 12; ++i) m2.push_back(static_cast<std::uint8_t>(i));
  m2.push_back(0x01);
  m2.push_back(0x04);
  m2.resize(29, 0);
  Bytes r24{0x24};
  r24.insert(r24.end(), m1.begin(), m1.end());
  r24.insert(r24.end(), m2.begin(), m2.end());
  put(out / "watchman", "events", Bytes{0x00} + frame({r23, r24}));
  put(out / "watchman", "flags", Bytes{0x03} + frame({r24, {0x26, 0x01}}));

  Bytes b{0x01, 0x00, 0x01, 0x3c};
  le32(b, 7);
  le32(b, 0x2000);
  b.resize(64, 0);
  Bytes ping{0x01, 0x00, 0x04, 0x0b};
  ping.resize(64, 0);
  Bytes release = b;
  release[8] = release[9] = 0;
  put(out / "buttons", "press_release", frame({ping, b, release}));

  Bytes l25{0x25, 0x03};
  le16(l25, 300);
  le32(l25, 123456);
  l25.resize(64, 0xff);
  Bytes l28{0x28, 9, 0x31};
  le32(l28, (100000u << 2));
  le32(l28, (5u << 27) | (100200u << 3) | 0x2u);
  l28.resize(64, 0xff);
  put(out / "light", "lh1_lh2", Bytes{0, 0, 0, 0} + frame({l25, l28}));

  // Light tracker: a synthetic two-station second of a still object, with IMU samples.
  {
    using namespace deixis::devices;
    const auto stations = synth::stations();
    const ViveConfig config = synth::tracker_config();
    LightPoseSolver model(LighthouseModelKind::lh2, stations, config.sensor_positions, config.sensor_normals);
    Pose object;
    object.position = Eigen::Vector3d(0.1, 0.0, 1.0);
    std::vector<std::uint8_t> ev;
    for (int k = 0; k < 12; ++k)
      for (std::size_t si = 0; si < stations.size(); ++si) {
        const double period = 48e6 / lh2_channel_rate_hz(stations[si].channel);
        const auto ticks = static_cast<std::uint32_t>(1000000 + si * 300000 + k * period);
        const synth::Turn t = synth::turn(model, static_cast<int>(si), stations[si], config, object, ticks);
        fuzz::put_sync(ev, t.sync);
        for (const LightPulse& p : t.pulses) fuzz::put_sweep(ev, p);
        for (int i = 0; i < 4; ++i) fuzz::put_imu(ev, 48000, Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d::Zero());
      }
    put(out / "light_tracker", "two_stations_still", Bytes(ev.begin(), ev.end()));
  }
  // The same for two Lighthouse 1 stations: a few cycles as a Watchman reports them.
  {
    using namespace deixis::devices;
    std::array<std::array<float, 2>, 2> tilt{};
    const auto stations = synth::lh1_stations(tilt);
    const ViveConfig config = synth::tracker_config();
    LightPoseSolver model(LighthouseModelKind::lh1, stations, config.sensor_positions, config.sensor_normals);
    Pose object;
    object.position = Eigen::Vector3d(0.1, 0.0, 1.0);
    std::vector<std::uint8_t> ev;
    for (int c = 0; c < 8; ++c) {
      for (const LightPulse& p : synth::lh1_cycle(model, stations, config, object, c, 1000000u + c * kLh1CycleTicks,
                                                  {c % 2 == 0, false}, 300.0))
        fuzz::put_sweep(ev, p);
      for (int i = 0; i < 2; ++i) fuzz::put_imu(ev, 60000, Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d::Zero());
    }
    put(out / "light_tracker", "lh1_two_stations_still", Bytes(ev.begin(), ev.end()));
  }
  put(out / "base_stations", "one_station",
      text_bytes("\"v\":\"0\"\n\"lighthouse0\":{\n\"index\":\"0\",\n\"id\":\"-5\",\n\"mode\":\"3\",\n"
                            "\"pose\":[\"1\",\"2\",\"3\",\"1\",\"0\",\"0\",\"0\"],\n"
                            "\"fcalphase\":[\"0\",\"-0.006\"],\n\"fcalogeemag\":[\"0.2\",\"0.1\"],\n"
                            "\"OOTXSet\":\"1\",\n\"PositionSet\":\"1\"\n}\n"));

  // A pcap with one interrupt completion carrying an IMU report.
  Bytes pcap;
  le32(pcap, 0xa1b2c3d4u); le16(pcap, 2); le16(pcap, 4); le32(pcap, 0); le32(pcap, 0);
  le32(pcap, 65535); le32(pcap, 220);
  const Bytes rep = imu_report(1, 5000);
  Bytes hdr(64, 0);
  hdr[8] = 'C'; hdr[9] = 1; hdr[10] = 0x81; hdr[11] = 5; hdr[12] = 1; hdr[14] = '-';
  hdr[32] = hdr[36] = static_cast<std::uint8_t>(rep.size());
  le32(pcap, 1); le32(pcap, 0); le32(pcap, static_cast<std::uint32_t>(hdr.size() + rep.size()));
  le32(pcap, static_cast<std::uint32_t>(hdr.size() + rep.size()));
  pcap.insert(pcap.end(), hdr.begin(), hdr.end());
  pcap.insert(pcap.end(), rep.begin(), rep.end());
  put(out / "pcap", "one_imu_report", pcap);

  const std::string glove =
      "deixis-glove-frames 1 right\n"
      "0.0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 "
      "1 0 0 0 0 0 0.17\n";
  put(out / "glove_files", "frames", Bytes(glove.begin(), glove.end()));
  Bytes rec{'D', 'X', 'H', 'I', 'D', 'R', 'E', 'C'};
  le32(rec, 1); le16(rec, 0x1234); le16(rec, 0x5678); le16(rec, 1); rec.push_back('S');
  for (std::uint64_t t : {0ull, 1000000ull}) {
    for (int i = 0; i < 8; ++i) rec.push_back(static_cast<std::uint8_t>(t >> (8 * i)));
    rec.push_back(0);
    rec.push_back(3);
    rec.insert(rec.end(), {0x20, 0x01, 0x02});
  }
  put(out / "glove_files", "raw_recording", rec);

  const std::string log =
      "0.001 INFO LOG synthetic\n"
      "0.5 T0 CONFIG {\"device_serial_number\":\"LHR-0\",\"lighthouse_config\":{\"modelPoints\":[[0,0,0]]}}\n"
      "1.0 T0 W 3 0 123456 0\n1.1 T0 Y 3 123000 0 0\n";
  put(out / "libsurvive_log", "synthetic", Bytes(log.begin(), log.end()));
}

void from_captures(const fs::path& out, const fs::path& shared) {
  const fs::path dir = shared / "fixtures" / "vive";
  if (!fs::is_directory(dir)) return;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 7 && name.substr(name.size() - 7) == ".rec.gz") {
      const deixis::devices::GunzipResult g = deixis::devices::read_maybe_gzip(entry.path().string());
      put(out / "libsurvive_log", name + ".head",
          Bytes(g.data.begin(), g.data.begin() + std::min<std::ptrdiff_t>(65536, static_cast<std::ptrdiff_t>(g.data.size()))));
      continue;
    }
    if (name.size() < 8 || name.substr(name.size() - 8) != ".pcap.gz") continue;
    std::string error;
    auto cap = deixis::devices::UsbmonCapture::load(entry.path().string(), error);
    if (!cap) continue;
    const deixis::devices::GunzipResult g = deixis::devices::read_maybe_gzip(entry.path().string());
    put(out / "pcap", name + ".head", Bytes(g.data.begin(), g.data.begin() + std::min<std::ptrdiff_t>(65536, static_cast<std::ptrdiff_t>(g.data.size()))));
    int dev = 0;
    for (const auto& d : cap->devices()) {
      ++dev;
      std::map<std::uint8_t, std::vector<Bytes>> by_id;
      for (const auto& s : d.steps) {
        auto& v = by_id[s.report.bytes[0]];
        if (v.size() < 24) v.emplace_back(s.report.bytes.begin(), s.report.bytes.begin() + static_cast<std::ptrdiff_t>(s.report.size));
      }
      const std::string stem = name + "." + std::to_string(dev);
      for (const auto& [id, reports] : by_id) {
        const char* target = id == 0x20 ? "vive_imu" : (id == 0x23 || id == 0x24) ? "watchman" : id == 0x01 ? "buttons"
                             : (id == 0x21 || id == 0x25 || id == 0x28) ? "light" : nullptr;
        if (!target) continue;
        Bytes seed = frame(reports);
        if (std::string(target) == "light") seed.insert(seed.begin(), 4, 0);
        if (std::string(target) == "watchman") seed.insert(seed.begin(), 0x01);
        put(out / target, stem + "." + std::to_string(id), seed);
      }
      auto it = d.feature_answers.find(0x11);
      if (it != d.feature_answers.end()) {
        std::vector<Bytes> chunks;
        for (const auto& a : it->second)
          if (!a.stalled) chunks.emplace_back(a.report.bytes.begin(), a.report.bytes.begin() + static_cast<std::ptrdiff_t>(a.report.size));
        put(out / "vive_config", stem, frame(chunks));
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: deixis_fuzz_seeds OUT_DIR [SHARED_DIR]\n");
    return 2;
  }
  synthetic(argv[1]);
  if (argc > 2) from_captures(argv[1], argv[2]);
  return 0;
}
