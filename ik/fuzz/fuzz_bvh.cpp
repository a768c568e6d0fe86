// Any bytes into parse_bvh: a file or an error in printable text with line
// and column, never a crash nor a reservation the text cannot back; an
// accepted file's frames go through forward kinematics and make a rig.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ik/bvh_reader.hpp"
#include "ik/rig_bvh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace deixis::ik;
  const std::string text(reinterpret_cast<const char*>(data), size);
  BvhFile f;
  const deixis::Status st = parse_bvh(text, "fuzz.bvh", f);
  if (!st) {
    if (st.message().rfind("fuzz.bvh:", 0) != 0) std::abort();
    for (unsigned char c : st.message())
      if (c < 0x20 || c > 0x7e) std::abort();
    return 0;
  }
  if (f.motion.size() > size) std::abort();  // at most one value per two bytes
  if (f.frame_count > 0) (void)bvh_positions(f, f.frame_count - 1);
  Rig rig;
  (void)rig_from_bvh(f, "fuzz.bvh", rig);
  return 0;
}
