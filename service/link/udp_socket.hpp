#pragma once
// A non-blocking IPv4 UDP socket and "host:port" addresses, for the link,
// the pose source and the renderer output. Owns its descriptor.
#include <cstddef>
#include <cstdint>
#include <string>

#include <netinet/in.h>

#include "../../io/status.hpp"

namespace deixis::service {

/// Parses "a.b.c.d:port" (IPv4 dotted quad; "localhost" means 127.0.0.1).
Status parse_address(const std::string& text, sockaddr_in& out);
std::string address_text(const sockaddr_in& a);
bool same_address(const sockaddr_in& a, const sockaddr_in& b) noexcept;
bool is_loopback(const sockaddr_in& a) noexcept;

class UdpSocket {
 public:
  UdpSocket() = default;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  UdpSocket(UdpSocket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  UdpSocket& operator=(UdpSocket&& o) noexcept;
  ~UdpSocket() { close(); }

  /// Binds (port 0: any free port). Large buffers: bursts must not drop locally.
  Status bind(const sockaddr_in& address);
  /// Only datagrams from `peer` are received from now on.
  Status connect(const sockaddr_in& peer);
  void close() noexcept;
  int fd() const noexcept { return fd_; }
  bool is_open() const noexcept { return fd_ >= 0; }
  sockaddr_in local_address() const noexcept;

  /// One datagram's size, or -1 when none is waiting. A size above
  /// `capacity` means the datagram was truncated: callers refuse and count it.
  long receive(std::uint8_t* data, std::size_t capacity, sockaddr_in& from) noexcept;
  bool send_to(const std::uint8_t* data, std::size_t size, const sockaddr_in& to) noexcept;
  bool send(const std::uint8_t* data, std::size_t size) noexcept;

 private:
  int fd_ = -1;
};

}  // namespace deixis::service
