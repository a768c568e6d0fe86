// libsurvive .rec event logs (text) and the summary built from them.
#include <string>

#include "devices/libsurvive_log.hpp"

using namespace deixis::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)looks_like_libsurvive_log(text);
  LibsurviveLog log;
  // A text without a final newline is refused as truncated; the same text
  // completed reaches the line parsers too.
  if (!parse_libsurvive_log(text, log).empty() && !text.empty() && text.back() != '\n')
    (void)parse_libsurvive_log(text + "\n", log);
  std::size_t sweeps = 0;
  for (const auto& d : log.devices) sweeps += d.sweeps.size();
  return sweeps > size;  // at most one sweep per input byte
}
