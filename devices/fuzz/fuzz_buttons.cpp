// Wired button report 0x01.
#include "devices/fuzz/fuzz_input.hpp"
#include "devices/vive_buttons.hpp"

using namespace deixis::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  WiredButtonDecoder decoder;
  ButtonState state, previous;
  int transitions = 0;
  fuzz::for_each_report(data, size, [&](ByteView r) {
    bool is_input = false;
    if (decoder.decode(r, is_input, state) == ParseError::none && is_input) {
      transitions += button_transitions(previous.pressed, state.pressed);
      previous = state;
    }
  });
  return transitions < 0;
}
