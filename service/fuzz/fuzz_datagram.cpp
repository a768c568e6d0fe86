// The link's outer layer: header parsing, authentication and the replay window on any bytes.
#include <cstddef>
#include <cstdint>

#include "service/link/seal.hpp"

using namespace deixis::service;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const LinkKey key = [] {
    crypto_ready();
    std::uint8_t psk[32] = {1, 2, 3};
    return derive_link_key(psk);
  }();
  static ReplayWindow window;
  DatagramHeader h;
  std::uint8_t plain[kMaxDatagramBytes];
  std::size_t n = 0;
  if (open_datagram(key, data, size, h, plain, sizeof plain, n) == OpenResult::ok) window.accept(h.epoch, h.sequence);
  if (peek_datagram_header(data, size, h)) window.accept(h.epoch, h.sequence);  // the window alone, on any order
  return 0;
}
