// The event encoding of fuzz_light_tracker (and its seeds): a byte stream of
// events, each a kind byte then its fields, little-endian:
//   kind % 4 == 0: sync   [channel][ticks u32][ootx bit]
//   kind % 4 == 1: sweep  [channel][sensor][ticks u32], and for channel 255
//                  (Lighthouse 1: flashes and sweeps by length) [length u16]
//   kind % 4 == 2: IMU    [dt ticks u16][accel 3 x i16][gyro 3 x i16] (1/1000 g, 1/1000 rad/s)
//   kind % 4 == 3: IMU    [dt ticks u16][accel 3 x f64][gyro 3 x f64] (any bits: NaN, inf)
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "devices/vive_driver.hpp"

namespace deixis::devices::fuzz {

template <typename Sink>
void for_each_light_event(const std::uint8_t* d, std::size_t n, Sink& sink) {
  std::size_t o = 0;
  std::uint64_t imu_ticks = 0;
  auto u32 = [&](std::size_t at) {
    return static_cast<std::uint32_t>(d[at]) | (static_cast<std::uint32_t>(d[at + 1]) << 8) |
           (static_cast<std::uint32_t>(d[at + 2]) << 16) | (static_cast<std::uint32_t>(d[at + 3]) << 24);
  };
  while (o < n) {
    const int kind = d[o++] % 4;
    if (kind == 0) {
      if (n - o < 6) return;
      sink.on_sync(LightSync{d[o], u32(o + 1), (d[o + 5] & 1) != 0, false});
      o += 6;
    } else if (kind == 1) {
      if (n - o < 6) return;
      LightPulse p;
      p.channel = d[o];
      p.sensor = d[o + 1];
      p.start_ticks = u32(o + 2);
      o += 6;
      if (p.channel == 255) {
        if (n - o < 2) return;
        p.length_ticks = static_cast<std::uint32_t>(d[o]) | (static_cast<std::uint32_t>(d[o + 1]) << 8);
        o += 2;
      }
      sink.on_light(p);
    } else {
      const std::size_t need = kind == 2 ? 14 : 50;
      if (n - o < need) return;
      ImuSample s;
      imu_ticks += static_cast<std::uint64_t>(d[o]) | (static_cast<std::uint64_t>(d[o + 1]) << 8);
      s.ticks = imu_ticks;
      s.time_s = imu_ticks / 48e6;
      for (int i = 0; i < 6; ++i) {
        double v;
        if (kind == 2) {
          std::int16_t x;
          std::memcpy(&x, d + o + 2 + 2 * i, 2);
          v = x * (i < 3 ? 9.80665e-3 : 1e-3);
        } else {
          std::memcpy(&v, d + o + 2 + 8 * i, 8);
        }
        (i < 3 ? s.accel_imu : s.gyro_imu)[i % 3] = v;
      }
      sink.on_imu(s);
      o += need;
    }
  }
}

// Encoders for the seeds.
inline void put_sync(std::vector<std::uint8_t>& out, const LightSync& s) {
  out.push_back(0);
  out.push_back(s.channel);
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(s.ticks >> (8 * i)));
  out.push_back(s.ootx ? 1 : 0);
}
inline void put_sweep(std::vector<std::uint8_t>& out, const LightPulse& p) {
  out.push_back(1);
  out.push_back(p.channel);
  out.push_back(p.sensor);
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(p.start_ticks >> (8 * i)));
  if (p.channel == 255) {
    out.push_back(static_cast<std::uint8_t>(p.length_ticks & 0xff));
    out.push_back(static_cast<std::uint8_t>((p.length_ticks >> 8) & 0xff));
  }
}
inline void put_imu(std::vector<std::uint8_t>& out, std::uint16_t dt, const Eigen::Vector3d& accel_g_milli,
                    const Eigen::Vector3d& gyro_milli) {
  out.push_back(2);
  out.push_back(static_cast<std::uint8_t>(dt & 0xff));
  out.push_back(static_cast<std::uint8_t>(dt >> 8));
  for (int i = 0; i < 6; ++i) {
    const auto v = static_cast<std::int16_t>(i < 3 ? accel_g_milli[i] : gyro_milli[i - 3]);
    out.push_back(static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) & 0xff));
    out.push_back(static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) >> 8));
  }
}

}  // namespace deixis::devices::fuzz
