// OOTX: the slow data stream a base station sends one bit per sync (one bit
// per rotor turn), carrying its factory calibration. Framing: a preamble of
// 17 zero bits and a one; then 16-bit words, most significant bit first, each
// followed by a sync bit that is always 1. The first word is the payload
// length in bytes (little-endian), then the payload (padded to an even
// length), then a CRC-32 (zlib's, little-endian) of the unpadded payload.
//
// Payload layouts (little-endian; f16 = IEEE half float), as tabulated in
// devices/README.md: Lighthouse 1 "v6" (33 bytes) and Lighthouse 2 "v15"
// (43 bytes).
#pragma once

#include <array>
#include <cstdint>

#include "base_station.hpp"
#include "bytes.hpp"

namespace deixis::devices {

/// Bit-by-bit OOTX framing. Fixed buffers; push_bit never allocates.
class OotxDecoder {
 public:
  static constexpr std::size_t kMaxPayload = 64;
  enum class Event : std::uint8_t { none, packet, bad_crc, bad_sync_bit, overflow };

  /// One received bit (0 or 1). Returns `packet` when a packet with a good CRC
  /// has just completed (then payload() holds it until the next push_bit).
  Event push_bit(bool bit);
  /// Drops any partial packet (a missed sync means a missing bit).
  void reset();

  ByteView payload() const { return {buffer_.data() + 2, length_}; }
  std::uint32_t packets() const { return packets_; }
  std::uint32_t bad_crcs() const { return bad_crcs_; }

 private:
  std::array<std::uint8_t, kMaxPayload + 8> buffer_{};
  std::uint32_t preamble_ = 0xffffffffu;
  std::size_t bits_ = 0;          // data bits written since the preamble
  int bits_since_sync_ = 0;       // data bits since the last sync bit
  bool framing_ = false;
  std::size_t length_ = 0;
  std::uint32_t packets_ = 0, bad_crcs_ = 0;
};

/// IEEE 754 half float to double.
double half_to_double(std::uint16_t h);

/// Lighthouse 2 payload ("v15", at least 43 bytes) into `out`'s id, channel
/// (mode_current & 0x7f), calibration and up vector. False when too short or
/// a term is not finite.
bool parse_ootx_lh2(ByteView payload, BaseStation& out);

/// Lighthouse 1 payload ("v6", at least 33 bytes). The tilt terms are sent as
/// angles; the model uses their tangent (as the v6 layout intends), which is
/// stored. Ogee terms stay zero.
bool parse_ootx_lh1(ByteView payload, BaseStation& out);

}  // namespace deixis::devices
