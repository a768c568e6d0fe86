// Configuration: 0x11 chunk assembly, zlib inflation, JSON parsing.
#include <string>

#include "devices/fuzz/fuzz_input.hpp"
#include "devices/vive_config.hpp"

using namespace deixis::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::string error;
  // As a raw zlib stream, and as JSON text.
  (void)parse_config_stream(ByteView{data + 1, size - 1}, &error);
  (void)parse_config_json(std::string(reinterpret_cast<const char*>(data), size), &error);
  // As a sequence of 0x11 chunk reports.
  ConfigAssembler assembler;
  fuzz::for_each_report(data, size, [&](ByteView r) {
    if (assembler.done()) return;
    if (assembler.add_chunk(r) == ConfigAssembler::Step::failed) assembler.reset();
  });
  if (assembler.done()) {
    const auto& c = assembler.compressed();
    (void)parse_config_stream(ByteView{c.data(), c.size()}, &error);
  }
  return 0;
}
