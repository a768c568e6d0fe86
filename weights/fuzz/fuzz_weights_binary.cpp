// Any bytes into parse_binary_weights: a complete model or an error that says
// why, never a crash; an accepted model's image reads back to the same image.
// The CRC makes random damage fail early, so the checksum is optionally
// recomputed (first input byte odd) to reach the checks behind it.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "weights/binary_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace deixis::weights;
  if (size == 0) return 0;
  std::vector<unsigned char> image(data + 1, data + size);
  if ((data[0] & 1) && image.size() >= 4) {
    const std::uint32_t crc = crc32(image.data(), image.size() - 4);
    for (int k = 0; k < 4; ++k) image[image.size() - 4 + static_cast<std::size_t>(k)] = static_cast<unsigned char>(crc >> (8 * k));
  }
  const LoadResult r = parse_binary_weights(image.data(), image.size(), "fuzz.bin");
  if (!r) {
    if (r.error.empty() || r.error.rfind("fuzz.bin: ", 0) != 0) std::abort();
    for (unsigned char c : r.error)
      if (c < 0x20 || c > 0x7e) std::abort();  // printable text only
    return 0;
  }
  const std::vector<unsigned char> written = binary_weights_image(*r.model);
  const LoadResult again = parse_binary_weights(written.data(), written.size(), "written.bin");
  if (!again || binary_weights_image(*again.model) != written) std::abort();
  return 0;
}
