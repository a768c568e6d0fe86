#pragma once
// Outside text quoted in a message: never a control byte on the user's
// terminal, never a screenful. Standard library only, so the binary weights
// reader (no JSON) can use it too.
#include <cstddef>
#include <string>

namespace deixis {

/// Printable form of a short piece of outside text for a message: control
/// bytes and non-ASCII bytes become \xNN, and it is cut at `max_chars`.
inline std::string printable(const std::string& s, std::size_t max_chars = 40) {
  std::string out;
  for (unsigned char c : s) {
    if (out.size() >= max_chars) {
      out += "...";
      break;
    }
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static const char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

}  // namespace deixis
