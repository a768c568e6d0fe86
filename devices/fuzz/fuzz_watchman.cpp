// Watchman reports 0x23 / 0x24 / 0x26 in both grammars and light modes.
#include <cstdlib>

#include "devices/fuzz/fuzz_input.hpp"
#include "devices/vive_watchman.hpp"

using namespace deixis::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  WatchmanDecoder decoder;
  decoder.set_grammar(data[0] & 1 ? WatchmanGrammar::flags : WatchmanGrammar::events);
  decoder.set_light_mode(data[0] & 2 ? WatchmanLightMode::raw_mode1 : WatchmanLightMode::lighthouse1);
  WatchmanEvents events;
  fuzz::for_each_report(data + 1, size - 1, [&](ByteView r) {
    decoder.on_host_feature(r);
    (void)decoder.decode(r, events);
    if (events.imu_count > events.imu.size() || events.button_count > events.buttons.size() ||
        events.light.pulse_count > events.light.pulses.size() || events.light.sync_count > events.light.syncs.size())
      std::abort();
  });
  return 0;
}
