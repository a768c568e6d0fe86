#include "vive_buttons.hpp"

namespace deixis::devices {

ParseError WiredButtonDecoder::decode(ByteView r, bool& is_input, ButtonState& out) {
  is_input = false;
  auto fail = [&](ParseError e) {
    stats_.reject(e);
    return e;
  };
  if (r.size < 1) return fail(ParseError::truncated);
  if (r[0] != 0x01) return fail(ParseError::wrong_id);
  if (r.size < kMinSize) return fail(ParseError::truncated);
  if (r.size > 64) return fail(ParseError::oversized);
  const std::uint16_t type = le16(r, 2);
  if ((type >> 8) == 0x3c) {
    is_input = true;
    out.pressed = le32(r, 8);
    out.touch_x = le16s(r, 20);
    out.touch_y = le16s(r, 22);
    out.trigger = le16(r, 26);
    out.has_touch = out.has_trigger = true;
  }
  ++stats_.accepted;
  return ParseError::none;
}

}  // namespace deixis::devices
