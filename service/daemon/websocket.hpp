#pragma once
// A minimal RFC 6455 WebSocket server for the browser viewer: it accepts
// connections on a TCP address, answers the opening handshake, and sends
// text messages to every open client. What a client sends is read and
// dropped, except close (answered) and ping (answered with pong). A client
// that cannot keep up (its socket buffer full) is disconnected rather than
// ever blocking the daemon. Fixed buffers per client; broadcasting never
// allocates.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <netinet/in.h>

#include "../../io/status.hpp"

namespace deixis::service {

/// SHA-1 (FIPS 180-4), for the handshake's Sec-WebSocket-Accept only.
void sha1(const std::uint8_t* data, std::size_t size, std::uint8_t digest[20]) noexcept;
/// The accept value for a client's Sec-WebSocket-Key.
std::string websocket_accept(const std::string& key);
/// Parses a handshake request; true and the key when it is a valid upgrade.
bool parse_websocket_request(const char* text, std::size_t size, std::string& key);

class WebSocketServer {
 public:
  static constexpr int kMaxClients = 8;
  ~WebSocketServer() { close(); }
  Status open(const sockaddr_in& address);
  void close() noexcept;
  bool is_open() const noexcept { return listen_fd_ >= 0; }
  sockaddr_in local_address() const noexcept;

  /// Accepts, reads handshakes and client frames. Returns the index of a
  /// client that has just completed its handshake, or -1 (call again until -1).
  int poll() noexcept;
  /// Sends one text message to every open client (or to `client` only).
  void send_text(const char* text, std::size_t size, int client = -1) noexcept;
  int open_clients() const noexcept;
  std::uint64_t dropped_clients() const noexcept { return dropped_; }
  std::uint64_t messages_sent() const noexcept { return sent_; }
  /// Changes whenever a client is accepted or goes (the daemon then re-reads descriptors()).
  std::uint64_t generation() const noexcept { return generation_; }
  void descriptors(std::vector<int>& out) const;

 private:
  struct Client {
    int fd = -1;
    bool open = false;  ///< handshake done
    std::array<char, 4096> buffer{};
    std::size_t used = 0;
  };
  void drop(Client& c) noexcept;
  void read_frames(Client& c) noexcept;
  bool send_all(Client& c, const std::uint8_t* data, std::size_t size) noexcept;

  int listen_fd_ = -1;
  std::array<Client, kMaxClients> clients_{};
  std::uint64_t dropped_ = 0, sent_ = 0, generation_ = 0;
};

}  // namespace deixis::service
