// Any bytes into parse_skeleton_json: a built skeleton or an error in
// printable text naming the source, never a crash; an accepted skeleton
// written back (describe, skeleton_json_text) reads back with the same joints.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ik/skeleton_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace deixis::ik;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Skeleton s;
  const deixis::Status st = parse_skeleton_json(text, "fuzz.json", s);
  if (!st) {
    if (st.message().rfind("fuzz.json: ", 0) != 0) std::abort();
    for (unsigned char c : st.message())
      if (c < 0x20 || c > 0x7e) std::abort();
    return 0;
  }
  Skeleton again;
  if (!parse_skeleton_json(skeleton_json_text(describe(s)), "written.json", again)) std::abort();
  if (again.joint_count != s.joint_count || again.head != s.head || again.wrist != s.wrist || again.tip != s.tip)
    std::abort();
  for (int j = 0; j < s.joint_count; ++j) {
    const auto k = static_cast<std::size_t>(j);
    if (again.names[k] != s.names[k] || again.parent[k] != s.parent[k] || again.offset_parent[k] != s.offset_parent[k])
      std::abort();
  }
  return 0;
}
