// Light reports 0x21 / 0x25 / 0x28 and the Watchman light blocks.
#include <cstdlib>

#include "devices/fuzz/fuzz_input.hpp"
#include "devices/vive_light.hpp"

using namespace deixis::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 4) return 0;
  const std::uint32_t reference = le32(ByteView{data, size}, 0);
  LightReportDecoder decoder;
  LightBatch batch;
  fuzz::for_each_report(data + 4, size - 4, [&](ByteView r) {
    (void)decoder.decode(r, reference, batch);
    batch.clear();
    (void)decode_watchman_lh1_light(r, reference, batch);
    for (std::size_t i = 0; i < batch.pulse_count; ++i)
      if (batch.pulses[i].length_ticks > 0xffff || batch.pulses[i].sensor > 31) std::abort();
    batch.clear();
    (void)decode_raw_mode1(r, reference, batch);
    if (batch.pulse_count > batch.pulses.size()) std::abort();
  });
  return 0;
}
