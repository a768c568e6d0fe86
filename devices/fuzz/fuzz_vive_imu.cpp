// IMU: report 0x20 ring decoding, range-mode report 0x01, scaling.
#include <cmath>
#include <cstdlib>

#include "devices/fuzz/fuzz_input.hpp"
#include "devices/vive_imu.hpp"

using namespace deixis::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ImuReportDecoder decoder;
  ImuScaler scaler;
  TickUnwrapper clock;
  ImuReportDecoder::Batch batch;
  fuzz::for_each_report(data, size, [&](ByteView r) {
    if (auto ranges = parse_range_modes(r)) scaler = ImuScaler(*ranges, ImuCalibration{});
    if (decoder.decode(r, batch) != ParseError::none) {
      if (batch.count != 0) std::abort();
      return;
    }
    if (batch.count > 3) std::abort();
    for (std::size_t i = 0; i < batch.count; ++i) {
      const ImuSample s = scaler.scale(batch.samples[i], clock.unwrap(batch.samples[i].ticks));
      if (!s.accel_imu.allFinite() || !s.gyro_imu.allFinite()) std::abort();
    }
  });
  return 0;
}
