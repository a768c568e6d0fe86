// The daemon's text parsers on any bytes: the configuration file, a control
// request line, the WebSocket opening handshake, and a pre-shared key file.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "service/daemon/config.hpp"
#include "service/daemon/websocket.hpp"
#include "service/link/seal.hpp"

using namespace deixis::service;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Referenced files resolve against /nonexistent: the parser must fail cleanly past them.
  (void)parse_config(text, "/nonexistent/deixisd.json");
  std::string key;
  (void)parse_websocket_request(text.data(), text.size(), key);
  std::array<std::uint8_t, 32> psk{};
  (void)parse_psk_hex(text, psk);
  return 0;
}
