// Vive report parsers against reports built from the documented layouts.
#include <algorithm>
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "devices/vive_buttons.hpp"
#include "devices/vive_config.hpp"
#include "devices/vive_imu.hpp"
#include "devices/vive_light.hpp"
#include "devices/vive_watchman.hpp"
#include "report_builders.hpp"

using namespace deixis::devices;
using namespace deixis::testing;

TEST_CASE("IMU ring: each sample once, oldest first, whatever the slot order") {
  ImuReportDecoder d;
  ImuReportDecoder::Batch b;
  // First report: sequence 10, 11, 12 placed in rotated slots.
  REQUIRE(d.decode(view(imu_report({imu_slot(11), imu_slot(12), imu_slot(10)})), b) == ParseError::none);
  REQUIRE(b.count == 3);
  CHECK(b.samples[0].sequence == 10);
  CHECK(b.samples[1].sequence == 11);
  CHECK(b.samples[2].sequence == 12);
  // Next report repeats 11 and 12 and adds 13.
  REQUIRE(d.decode(view(imu_report({imu_slot(13), imu_slot(11), imu_slot(12)})), b) == ParseError::none);
  REQUIRE(b.count == 1);
  CHECK(b.samples[0].sequence == 13);
  CHECK(b.samples[0].ticks == 1000u + 48000u * 13);
  CHECK(b.samples[0].accel[2] == 4096);
  // The same report again brings nothing new.
  REQUIRE(d.decode(view(imu_report({imu_slot(13), imu_slot(11), imu_slot(12)})), b) == ParseError::none);
  CHECK(b.count == 0);
  CHECK(d.repeated_samples() == 5);
  // Across the 8-bit sequence wrap.
  ImuReportDecoder w;
  REQUIRE(w.decode(view(imu_report({imu_slot(254), imu_slot(255), imu_slot(0)})), b) == ParseError::none);
  REQUIRE(b.count == 3);
  CHECK(b.samples[2].sequence == 0);
  REQUIRE(w.decode(view(imu_report({imu_slot(1), imu_slot(2), imu_slot(0)})), b) == ParseError::none);
  REQUIRE(b.count == 2);
  CHECK(b.samples[0].sequence == 1);
  CHECK(b.samples[1].sequence == 2);
}

TEST_CASE("IMU reports that are truncated, oversized, mis-numbered or inconsistent are counted, not decoded") {
  ImuReportDecoder d;
  ImuReportDecoder::Batch b;
  Bytes good = imu_report({imu_slot(1), imu_slot(2), imu_slot(3)});
  Bytes shorter(good.begin(), good.end() - 1);
  CHECK(d.decode(view(shorter), b) == ParseError::truncated);
  Bytes longer = good;
  longer.resize(65, 0);
  CHECK(d.decode(view(longer), b) == ParseError::oversized);
  Bytes wrong = good;
  wrong[0] = 0x21;
  CHECK(d.decode(view(wrong), b) == ParseError::wrong_id);
  CHECK(d.decode(view(imu_report({imu_slot(1), imu_slot(50), imu_slot(3)})), b) == ParseError::bad_field);
  CHECK(b.count == 0);
  CHECK(d.stats().rejected == 4);
  CHECK(d.stats().accepted == 0);
}

TEST_CASE("Range modes and calibration give SI units") {
  const Bytes modes{0x01, 0x03, 0x02};
  const auto r = parse_range_modes(view(modes));
  REQUIRE(r);
  CHECK(r->gyro_full_scale_dps == 2000.0);
  CHECK(r->accel_full_scale_g == 8.0);
  CHECK(r->from_device);
  ParseError e{};
  CHECK_FALSE(parse_range_modes(view(Bytes{0x01, 0x05, 0x02}), &e));
  CHECK(e == ParseError::bad_field);
  CHECK_FALSE(parse_range_modes(view(Bytes{0x01, 0x03}), &e));
  CHECK(e == ParseError::truncated);

  ImuCalibration cal;
  cal.acc_scale = Eigen::Vector3d(1.0, 1.0, 1.01);
  cal.acc_bias_mps2 = Eigen::Vector3d(0.0, 0.0, 0.1);
  cal.gyro_bias_radps = Eigen::Vector3d(0.01, 0.0, 0.0);
  const ImuScaler s(*r, cal);
  RawImuSample raw;
  raw.accel = {0, -4096, 4096};
  raw.gyro = {16384, 0, -16384};
  const ImuSample x = s.scale(raw, 48000000);
  CHECK(x.time_s == Approx(1.0));
  // 4096 counts of +/-8 g full scale (32768 counts) is 1 g.
  CHECK(x.accel_imu.y() == Approx(-kStandardGravity));
  CHECK(x.accel_imu.z() == Approx(kStandardGravity * 1.01 - 0.1));
  // Half of 2000 deg/s.
  CHECK(x.gyro_imu.x() == Approx(1000.0 * M_PI / 180.0 - 0.01));
  CHECK(x.gyro_imu.z() == Approx(-1000.0 * M_PI / 180.0));
}

namespace {
const char* kConfigJson =
    R"({"model_number":"Test Tracker","device_serial_number":"LHR-TEST0001","device_class":"generic_tracker",)"
    R"("device_vid":10462,"device_pid":8960,)"
    R"("lighthouse_config":{"modelPoints":[[0,0,0.1],[0,0.1,0],[0.1,0,0]],)"
    R"("modelNormals":[[0,0,1],[0,1,0],[1,0,0]],"channelMap":[4,0,7]},)"
    R"("imu":{"acc_scale":[1.001,1,0.99],"acc_bias":[0.1,-0.2,0.3],"gyro_scale":[1,1,1],"gyro_bias":[0.01,0.02,0.03]}})";
}

TEST_CASE("Configuration: 0x11 chunks joined, inflated and parsed back to what was written") {
  const Bytes z = zlib_compress(kConfigJson);
  ConfigAssembler a;
  ConfigAssembler::Step step = ConfigAssembler::Step::need_more;
  std::size_t chunks = 0;
  for (const auto& c : config_chunks(z, 40)) {
    step = a.add_chunk(view(c));
    ++chunks;
    REQUIRE(step != ConfigAssembler::Step::failed);
  }
  CHECK(step == ConfigAssembler::Step::done);
  CHECK(a.compressed() == z);
  std::string why;
  const auto c = parse_config_stream(ByteView{a.compressed().data(), a.compressed().size()}, &why);
  REQUIRE(c);
  CHECK(why.empty());
  CHECK(c->model_number == "Test Tracker");
  CHECK(c->serial == "LHR-TEST0001");
  CHECK(c->device_vid == 10462);
  CHECK(c->sensor_count() == 3);
  CHECK(c->sensor_normals.size() == 3);
  CHECK(c->channel_map == std::vector<int>{4, 0, 7});
  CHECK(c->sensor_positions[1].y() == Approx(0.1));
  CHECK(c->imu.acc_bias_mps2.z() == Approx(0.3));
  CHECK(c->imu.gyro_bias_radps.y() == Approx(0.02));
  CHECK_FALSE(c->is_hmd());
}

TEST_CASE("Configuration: older layout with top-level calibration and model_name") {
  const std::string old = R"({"model_name":"Old Tracker","device_class":"hmd","acc_bias":[1,2,3],)"
                          R"("lighthouse_config":{"modelPoints":[[0,0,0]],"modelNormals":[[0,0,1]]}})";
  std::string why;
  const auto c = parse_config_json(old, &why);
  REQUIRE(c);
  CHECK(c->model_number == "Old Tracker");
  CHECK(c->is_hmd());
  CHECK(c->imu.acc_bias_mps2.y() == 2.0);
  CHECK_FALSE(c->imu_axes.present);
}

TEST_CASE("Configuration: first-generation frames as trackref_from_imu / trackref_from_head poses") {
  // qx qy qz qw px py pz: the 2016 headset's IMU is turned half a turn about z.
  const std::string gen1 = R"({"device_class":"hmd","trackref_from_imu":[0,0,-1,0,0.01,-0.02,0.05],)"
                           R"("trackref_from_head":[0,-1,0,0,0,0,-0.02],)"
                           R"("lighthouse_config":{"modelPoints":[[0,0,0]],"modelNormals":[[0,0,1]]}})";
  std::string why;
  const auto c = parse_config_json(gen1, &why);
  REQUIRE(c);
  REQUIRE(c->imu_axes.present);
  CHECK(c->imu_axes.plus_x.isApprox(Eigen::Vector3d(-1, 0, 0)));
  CHECK(c->imu_axes.plus_z.isApprox(Eigen::Vector3d(0, 0, 1)));
  CHECK(c->imu_axes.position.isApprox(Eigen::Vector3d(0.01, -0.02, 0.05)));
  REQUIRE(c->head.present);
  CHECK(c->head.plus_x.isApprox(Eigen::Vector3d(-1, 0, 0)));
  CHECK(c->head.plus_z.isApprox(Eigen::Vector3d(0, 0, -1)));
  CHECK_FALSE(parse_config_json(R"({"trackref_from_imu":[0,0,0,2,0,0,0]})", &why));
  CHECK_THAT(why, Catch::Contains("trackref_from_imu"));
  CHECK_FALSE(parse_config_json(R"({"trackref_from_head":[0,0,1]})", &why));
  CHECK_THAT(why, Catch::Contains("trackref_from_head"));
}

TEST_CASE("Configuration errors name what is wrong") {
  std::string why;
  Bytes z = zlib_compress(kConfigJson);
  Bytes truncated(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2));
  CHECK_FALSE(parse_config_stream(view(truncated), &why));
  CHECK_THAT(why, Catch::Contains("truncated"));
  Bytes corrupt = z;
  corrupt[z.size() / 2] ^= 0x5a;
  corrupt[z.size() / 2 + 1] ^= 0xa5;
  CHECK_FALSE(parse_config_stream(view(corrupt), &why));
  CHECK_FALSE(why.empty());
  CHECK_FALSE(parse_config_json("{not json", &why));
  CHECK_THAT(why, Catch::Contains("JSON"));
  CHECK_FALSE(parse_config_json(R"({"lighthouse_config":{"modelPoints":[[0,0,0],[1,1,1]],"modelNormals":[[0,0,1]]}})",
                                &why));
  CHECK_THAT(why, Catch::Contains("normals"));
  CHECK_FALSE(parse_config_json(R"({"imu":{"acc_bias":[1,"x",3]}})", &why));
  CHECK_THAT(why, Catch::Contains("acc_bias"));

  ConfigAssembler a;
  ParseError e{};
  CHECK(a.add_chunk(view(Bytes{0x11, 63, 1, 2}), &e) == ConfigAssembler::Step::failed);
  CHECK(e == ParseError::bad_field);
  CHECK(a.add_chunk(view(Bytes{0x12, 1, 1}), &e) == ConfigAssembler::Step::failed);
  CHECK(e == ParseError::wrong_id);
}

TEST_CASE("Watchman event grammar: IMU, buttons and battery events") {
  WatchmanDecoder d;
  WatchmanEvents ev;
  Bytes payload{0xe8};  // IMU event
  const Bytes imu = imu_block(0x42, 100, -200, 4096, 7, -8, 9);
  payload.insert(payload.end(), imu.begin(), imu.end());
  REQUIRE(d.decode(view(report23(watchman_message(0x1234, payload))), ev) == ParseError::none);
  REQUIRE(ev.imu_count == 1);
  CHECK(ev.imu[0].ticks == ((0x1234u << 16) | (0x42u << 8)));
  CHECK(ev.imu[0].accel[1] == -200);
  CHECK(ev.imu[0].gyro[2] == 9);

  // Button byte then trigger byte (flags 111 1 0 101), then a battery event.
  REQUIRE(d.decode(view(report23(watchman_message(0x0100, Bytes{0xf5, 0x04, 0x80, 0xe1, 0x64}))), ev) ==
          ParseError::none);
  REQUIRE(ev.button_count == 1);
  CHECK(ev.buttons[0].pressed == 0x04);
  CHECK(ev.buttons[0].trigger == 0x80 << 7);
  CHECK(ev.has_battery);
  CHECK(ev.battery == 0x64);
  CHECK(d.grammar() == WatchmanGrammar::events);
  // A trigger-only event keeps the buttons held before.
  Bytes trigger_only(1, 0xf4);
  trigger_only.push_back(0x10);
  REQUIRE(d.decode(view(report23(watchman_message(0x0101, trigger_only))), ev) == ParseError::none);
  REQUIRE(ev.button_count == 1);
  CHECK(ev.buttons[0].pressed == 0x04);
  CHECK(ev.buttons[0].trigger == 0x10 << 7);
}

TEST_CASE("Watchman flag grammar and automatic grammar switch") {
  WatchmanDecoder d;
  WatchmanEvents ev;
  Bytes payload{0xa0};  // IMU and input blocks
  const Bytes imu = imu_block(0x10, 1, 2, 3, 4, 5, 6);
  payload.insert(payload.end(), imu.begin(), imu.end());
  payload.push_back(0x01);  // input flags: a button byte follows
  payload.push_back(0x02);
  const Bytes r = report23(watchman_message(0x0203, payload));
  // Three messages that only parse in the other grammar switch the decoder.
  CHECK(d.decode(view(r), ev) != ParseError::none);
  CHECK(d.decode(view(r), ev) != ParseError::none);
  CHECK(d.decode(view(r), ev) == ParseError::none);
  CHECK(d.grammar() == WatchmanGrammar::flags);
  CHECK(d.grammar_switches() == 1);
  REQUIRE(ev.imu_count == 1);
  CHECK(ev.imu[0].ticks == ((0x0203u << 16) | (0x10u << 8)));
  REQUIRE(ev.button_count == 1);
  CHECK(ev.buttons[0].pressed == 0x02);
  CHECK(d.stats().rejected == 2);

  // The host's light-mode command changes how flag-grammar light is read.
  CHECK(d.light_mode() == WatchmanLightMode::lighthouse1);
  d.on_host_feature(view(Bytes{0xff, 0x87, 0x06, 0x01, 0x01, 0x00, 0x02, 0x00, 0x00}));
  CHECK(d.light_mode() == WatchmanLightMode::raw_mode1);
  Bytes light{0x10, 0x21};  // light flag; channel 2
  put32(light, (3u << 27) | (0x123456u << 3) | 0x2u);
  REQUIRE(d.decode(view(report23(watchman_message(0x0212, light))), ev) == ParseError::none);
  REQUIRE(ev.light.pulse_count == 1);
  CHECK(ev.light.pulses[0].sensor == 3);
  CHECK(ev.light.pulses[0].channel == 2);
  CHECK((ev.light.pulses[0].start_ticks & 0xffffffu) == 0x123456u);
}

TEST_CASE("Watchman report 0x24: a bad message does not hide the good one") {
  WatchmanDecoder d;
  WatchmanEvents ev;
  Bytes good{0xe8};
  const Bytes imu = imu_block(1, 1, 1, 1, 1, 1, 1);
  good.insert(good.end(), imu.begin(), imu.end());
  Bytes r{0x24};
  const Bytes m1 = watchman_message(0x0100, good);
  Bytes m2 = watchman_message(0x0101, good);
  m2[1] = 40;  // length past the 29-byte message
  r.insert(r.end(), m1.begin(), m1.end());
  r.insert(r.end(), m2.begin(), m2.end());
  CHECK(d.decode(view(r), ev) == ParseError::bad_field);
  CHECK(ev.imu_count == 1);
  CHECK(d.rejected_messages() == 1);
  Bytes shorter(r.begin(), r.begin() + 50);
  CHECK(d.decode(view(shorter), ev) == ParseError::truncated);
  r.resize(70, 0);
  CHECK(d.decode(view(r), ev) == ParseError::oversized);
}

TEST_CASE("Lighthouse 1 Watchman light: delta-coded pulses decode to their edges") {
  const std::uint32_t T = 0x00abcdef;
  // Separate, overlapping and nested pulses, with deltas needing 1 to 3 bytes.
  const std::vector<std::vector<Lh1Pulse>> cases = {
      {{3, T - 1000, T - 800}, {5, T - 300, T}},
      {{7, T - 400, T - 100}, {2, T - 350, T}},
      {{1, T - 20000, T}, {9, T - 15000, T - 14000}, {4, T - 5, T - 1}},
  };
  for (const auto& pulses : cases) {
    const Bytes block = encode_lh1_light(pulses);
    LightBatch b;
    REQUIRE(decode_watchman_lh1_light(view(block), T, b) == ParseError::none);
    REQUIRE(b.pulse_count == pulses.size());
    for (const auto& p : pulses) {
      const auto* hit = std::find_if(b.pulses.begin(), b.pulses.begin() + static_cast<std::ptrdiff_t>(b.pulse_count),
                                     [&](const LightPulse& q) { return q.sensor == p.sensor; });
      REQUIRE(hit != b.pulses.begin() + static_cast<std::ptrdiff_t>(b.pulse_count));
      CHECK(hit->start_ticks == p.rise);
      CHECK(hit->length_ticks == p.fall - p.rise);
    }
  }
  // Light arrives late over the radio, never ahead of its message: the
  // newest edge's upper byte is the latest at or before the message time,
  // even when it lags by more than half the 24-bit range (vive_cal's
  // controller: up to ~170 ms); nearest would put it 2^24 ticks ahead.
  {
    const std::uint32_t truth = 0x9b1087e4u, message = 0x9bd80000u;  // 13.1 M ticks (272 ms) late
    LightBatch late;
    REQUIRE(decode_watchman_lh1_light(view(encode_lh1_light({{6, truth - 300, truth}})), message, late) == ParseError::none);
    REQUIRE(late.pulse_count == 1);
    CHECK(late.pulses[0].start_ticks == truth - 300);
    CHECK(nearest_ticks24(truth & 0xffffffu, message) == truth + 0x01000000u);
    CHECK(latest_ticks24(0x123456u, 0x12ff0000u, 0x40000u) == 0x12123456u);
    CHECK(latest_ticks24(0x020000u, 0x12010000u, 0x40000u) == 0x12020000u);  // within the slack
    CHECK(latest_ticks24(0x060000u, 0x12010000u, 0x40000u) == 0x11060000u);
  }
  // An inconsistent block: one sensor byte too many.
  Bytes bad = encode_lh1_light(cases[0]);
  bad.insert(bad.begin(), 0x08);
  LightBatch b;
  CHECK(decode_watchman_lh1_light(view(bad), T, b) != ParseError::none);
}

TEST_CASE("Light reports 0x21, 0x25 and 0x28") {
  LightReportDecoder d;
  LightBatch b;
  Bytes r25{0x25};
  for (int i = 0; i < 9; ++i) {
    r25.push_back(i < 2 ? static_cast<std::uint8_t>(10 + i) : 0xff);
    put16(r25, static_cast<std::uint16_t>(100 * (i + 1)));
    put32(r25, 5000u + static_cast<std::uint32_t>(i));
  }
  REQUIRE(d.decode(view(r25), 0, b) == ParseError::none);
  REQUIRE(b.pulse_count == 2);
  CHECK(b.pulses[1].sensor == 11);
  CHECK(b.pulses[1].length_ticks == 200);
  CHECK(b.pulses[1].start_ticks == 5001);

  Bytes r21{0x21};
  for (int i = 0; i < 7; ++i) {
    put16(r21, i == 0 ? 17 : 0xffff);
    put16(r21, 321);
    put32(r21, 777);
  }
  r21.push_back(0);
  REQUIRE(d.decode(view(r21), 0, b) == ParseError::none);
  REQUIRE(b.pulse_count == 1);
  CHECK(b.pulses[0].sensor == 17);
  CHECK(b.pulses[0].length_ticks == 321);

  // Raw mode 1: a channel byte, a sync word and a sweep word, 24-bit times
  // completed with the reference's top byte.
  Bytes r28{0x28, 9, 0x51};
  put32(r28, (1u << 26) | (0xfffff0u << 2));
  put32(r28, (12u << 27) | (0x000010u << 3) | 0x2u);
  const std::uint32_t reference = 0x13000005;
  REQUIRE(d.decode(view(r28), reference, b) == ParseError::none);
  REQUIRE(b.sync_count == 1);
  CHECK(b.syncs[0].channel == 5);
  CHECK(b.syncs[0].ootx);
  CHECK(b.syncs[0].ticks == 0x12fffff0u);  // just before the reference, across the byte boundary
  REQUIRE(b.pulse_count == 1);
  CHECK(b.pulses[0].sensor == 12);
  CHECK(b.pulses[0].start_ticks == 0x13000010u);

  Bytes no_channel{0x28, 4};
  put32(no_channel, 0x2);
  CHECK(d.decode(view(no_channel), 0, b) == ParseError::bad_field);
  CHECK(d.decode(view(Bytes{0x28, 3, 0x51, 0x00, 0x00}), 0, b) == ParseError::truncated);
  CHECK(d.decode(view(Bytes{0x28, 60, 0x51}), 0, b) == ParseError::bad_field);
  CHECK(d.stats().rejected == 3);
}

TEST_CASE("Wired buttons: input reports carry the button bits, pings do not") {
  WiredButtonDecoder d;
  ButtonState s;
  bool input = false;
  Bytes ping{0x01, 0x00, 0x04, 0x0b};
  ping.resize(64, 0);
  REQUIRE(d.decode(view(ping), input, s) == ParseError::none);
  CHECK_FALSE(input);
  Bytes press{0x01, 0x00, 0x01, 0x3c};
  put32(press, 9);
  put32(press, 0x2004);
  press.resize(64, 0);
  press[26] = 0x34;
  press[27] = 0x12;
  REQUIRE(d.decode(view(press), input, s) == ParseError::none);
  CHECK(input);
  CHECK(s.pressed == 0x2004u);
  CHECK(s.trigger == 0x1234);
  CHECK(button_transitions(0, s.pressed) == 2);
  CHECK(button_transitions(s.pressed, 0x0004) == 1);
  CHECK(d.decode(view(Bytes(press.begin(), press.begin() + 20)), input, s) == ParseError::truncated);
  Bytes big = press;
  big.resize(65, 0);
  CHECK(d.decode(view(big), input, s) == ParseError::oversized);
}

TEST_CASE("Random reports never crash a parser and every one is counted") {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> byte(0, 255), length(0, 80);
  ImuReportDecoder imu;
  WatchmanDecoder wm;
  LightReportDecoder light;
  WiredButtonDecoder buttons;
  ImuReportDecoder::Batch ib;
  WatchmanEvents we;
  LightBatch lb;
  ButtonState bs;
  const std::uint8_t ids[] = {0x20, 0x23, 0x24, 0x21, 0x25, 0x28, 0x01};
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    Bytes r(static_cast<std::size_t>(length(rng)));
    for (auto& x : r) x = static_cast<std::uint8_t>(byte(rng));
    if (!r.empty()) r[0] = ids[i % 7];
    bool input = false;
    (void)imu.decode(view(r), ib);
    (void)wm.decode(view(r), we);
    (void)light.decode(view(r), static_cast<std::uint32_t>(i), lb);
    (void)buttons.decode(view(r), input, bs);
    (void)decode_watchman_lh1_light(view(r), 0, lb);
    REQUIRE(we.imu_count <= we.imu.size());
    REQUIRE(lb.pulse_count <= lb.pulses.size());
  }
  CHECK(imu.stats().accepted + imu.stats().rejected == n);
  CHECK(wm.stats().accepted + wm.stats().rejected == n);
  CHECK(light.stats().accepted + light.stats().rejected == n);
  CHECK(buttons.stats().accepted + buttons.stats().rejected == n);
  CHECK(imu.stats().rejected > 0);
  CHECK(wm.stats().rejected > 0);
}
