#include "udp_socket.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

namespace deixis::service {

Status parse_address(const std::string& text, sockaddr_in& out) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    return Status::error("'" + text + "' is not host:port");
  std::string host = text.substr(0, colon);
  const std::string port_text = text.substr(colon + 1);
  if (host == "localhost") host = "127.0.0.1";
  char* end = nullptr;
  const long port = std::strtol(port_text.c_str(), &end, 10);
  if (end != port_text.c_str() + port_text.size() || port < 0 || port > 65535)
    return Status::error("'" + text + "': port '" + port_text + "' is not 0..65535");
  std::memset(&out, 0, sizeof out);
  out.sin_family = AF_INET;
  out.sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &out.sin_addr) != 1)
    return Status::error("'" + text + "': '" + host + "' is not an IPv4 address");
  return Status::ok();
}

std::string address_text(const sockaddr_in& a) {
  char buf[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(ntohs(a.sin_port));
}

bool same_address(const sockaddr_in& a, const sockaddr_in& b) noexcept {
  return a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}

bool is_loopback(const sockaddr_in& a) noexcept { return (ntohl(a.sin_addr.s_addr) >> 24) == 127; }

UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

Status UdpSocket::bind(const sockaddr_in& address) {
  close();
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return Status::error("cannot create a UDP socket: " + std::string(std::strerror(errno)));
  const int size = 1 << 21;
  ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
  ::setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &size, sizeof size);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int e = errno;
    close();
    return Status::error("cannot bind UDP " + address_text(address) + ": " + std::strerror(e));
  }
  return Status::ok();
}

Status UdpSocket::connect(const sockaddr_in& peer) {
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&peer), sizeof peer) != 0)
    return Status::error("cannot connect UDP to " + address_text(peer) + ": " + std::strerror(errno));
  return Status::ok();
}

void UdpSocket::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

sockaddr_in UdpSocket::local_address() const noexcept {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n);
  return a;
}

long UdpSocket::receive(std::uint8_t* data, std::size_t capacity, sockaddr_in& from) noexcept {
  for (;;) {
    socklen_t n = sizeof from;
    const ssize_t r = ::recvfrom(fd_, data, capacity, MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &n);
    if (r < 0) {
      if (errno == EINTR) continue;
      return -1;  // EAGAIN: nothing waiting; ECONNREFUSED on a connected socket: try again later
    }
    return static_cast<long>(r);  // may exceed capacity (MSG_TRUNC): the caller refuses it
  }
}

bool UdpSocket::send_to(const std::uint8_t* data, std::size_t size, const sockaddr_in& to) noexcept {
  for (;;) {
    const ssize_t r = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    if (r < 0 && errno == EINTR) continue;
    return r == static_cast<ssize_t>(size);
  }
}

bool UdpSocket::send(const std::uint8_t* data, std::size_t size) noexcept {
  for (;;) {
    const ssize_t r = ::send(fd_, data, size, 0);
    if (r < 0 && errno == EINTR) continue;
    return r == static_cast<ssize_t>(size);
  }
}

}  // namespace deixis::service
