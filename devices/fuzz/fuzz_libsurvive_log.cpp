// libsurvive .rec event logs (text) and the summary built from them.
#include <string>

#include "devices/libsurvive_log.hpp"

using namespace deixis::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)looks_like_libsurvive_log(text);
  LibsurviveLog log;
  (void)parse_libsurvive_log(text, log);
  std::size_t sweeps = 0;
  for (const auto& d : log.devices) sweeps += d.sweeps.size();
  return sweeps > size;  // at most one sweep per input byte
}
