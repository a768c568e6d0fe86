#pragma once
// What deixisd sends the local renderer: one remote avatar at one display
// time, in this room (service/README.md "Renderer packet" and "WebSocket
// messages"). Binary over UDP; JSON text for the browser viewer. Both carry
// a format version. Encoding never allocates.
#include <cstddef>
#include <cstdint>

#include "../link/packets.hpp"
#include "remote_avatar.hpp"

namespace deixis::service {

inline constexpr std::uint8_t kRenderMagic[4] = {'D', 'X', 'A', 'V'};
inline constexpr std::uint8_t kRenderVersion = 1;
inline constexpr int kJsonVersion = 1;

struct RenderFrame {
  std::uint64_t sequence = 0;  ///< per avatar output stream, from 1
  double display_time_s = 0.0; ///< this site's monotonic clock
  AvatarState state = AvatarState::idle;
  AvatarFrame avatar;
};

std::size_t encode_render_packet(const RenderFrame& f, std::uint8_t* out, std::size_t capacity) noexcept;
bool decode_render_packet(const std::uint8_t* data, std::size_t size, RenderFrame& out) noexcept;
/// One JSON object (no newline); 0 if it does not fit.
std::size_t format_render_json(const RenderFrame& f, char* out, std::size_t capacity) noexcept;

}  // namespace deixis::service
