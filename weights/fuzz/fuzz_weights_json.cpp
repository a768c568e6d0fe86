// Any bytes into parse_json_weights: a complete model or an error that says
// why, never a crash; an accepted model written back reads back identical.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "weights/binary_format.hpp"
#include "weights/json_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace deixis::weights;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const LoadResult r = parse_json_weights(text, "fuzz.json");
  if (!r) {
    if (r.error.empty() || r.error.rfind("fuzz.json: ", 0) != 0) std::abort();  // names the source, says why
    for (unsigned char c : r.error)
      if (c < 0x20 || c > 0x7e) std::abort();  // printable text only
    return 0;
  }
  const LoadResult again = parse_json_weights(json_weights_text(*r.model), "written.json");
  if (!again || binary_weights_image(*again.model) != binary_weights_image(*r.model)) std::abort();
  return 0;
}
