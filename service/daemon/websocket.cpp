#include "websocket.hpp"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <sodium.h>

#include "../link/udp_socket.hpp"

namespace deixis::service {

namespace {
std::uint32_t rotl(std::uint32_t x, int n) { return (x << n) | (x >> (32 - n)); }
}  // namespace

void sha1(const std::uint8_t* data, std::size_t size, std::uint8_t digest[20]) noexcept {
  std::uint32_t h[5] = {0x67452301u, 0xEFCDAB89u, 0x98BADCFEu, 0x10325476u, 0xC3D2E1F0u};
  const std::uint64_t bits = std::uint64_t(size) * 8u;
  // Message, 0x80, zeros, then the 64-bit length: whole 64-byte blocks.
  const std::size_t total = ((size + 8) / 64 + 1) * 64;
  for (std::size_t off = 0; off < total; off += 64) {
    std::uint8_t block[64];
    for (std::size_t i = 0; i < 64; ++i) {
      const std::size_t k = off + i;
      if (k < size) block[i] = data[k];
      else if (k == size) block[i] = 0x80;
      else if (k >= total - 8) block[i] = std::uint8_t(bits >> (8 * (total - 1 - k)));
      else block[i] = 0;
    }
    std::uint32_t w[80];
    for (int t = 0; t < 16; ++t)
      w[t] = (std::uint32_t(block[4 * t]) << 24) | (std::uint32_t(block[4 * t + 1]) << 16) |
             (std::uint32_t(block[4 * t + 2]) << 8) | std::uint32_t(block[4 * t + 3]);
    for (int t = 16; t < 80; ++t) w[t] = rotl(w[t - 3] ^ w[t - 8] ^ w[t - 14] ^ w[t - 16], 1);
    std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4];
    for (int t = 0; t < 80; ++t) {
      std::uint32_t f, k;
      if (t < 20) f = (b & c) | (~b & d), k = 0x5A827999u;
      else if (t < 40) f = b ^ c ^ d, k = 0x6ED9EBA1u;
      else if (t < 60) f = (b & c) | (b & d) | (c & d), k = 0x8F1BBCDCu;
      else f = b ^ c ^ d, k = 0xCA62C1D6u;
      const std::uint32_t tmp = rotl(a, 5) + f + e + k + w[t];
      e = d;
      d = c;
      c = rotl(b, 30);
      b = a;
      a = tmp;
    }
    h[0] += a, h[1] += b, h[2] += c, h[3] += d, h[4] += e;
  }
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 4; ++k) digest[4 * i + k] = std::uint8_t(h[i] >> (24 - 8 * k));
}

std::string websocket_accept(const std::string& key) {
  const std::string s = key + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11";  // RFC 6455 section 1.3
  std::uint8_t d[20];
  sha1(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(), d);
  char b64[64];
  sodium_bin2base64(b64, sizeof b64, d, sizeof d, sodium_base64_VARIANT_ORIGINAL);
  return b64;
}

namespace {
bool iequal_prefix(const char* line, std::size_t n, const char* name) {
  const std::size_t m = std::strlen(name);
  if (n < m) return false;
  for (std::size_t i = 0; i < m; ++i)
    if (std::tolower(static_cast<unsigned char>(line[i])) != std::tolower(static_cast<unsigned char>(name[i]))) return false;
  return true;
}
}  // namespace

bool parse_websocket_request(const char* text, std::size_t size, std::string& key) {
  const std::string req(text, size);
  if (req.compare(0, 4, "GET ") != 0) return false;
  bool upgrade = false, version = false;
  key.clear();
  std::size_t pos = req.find("\r\n");
  while (pos != std::string::npos && pos + 2 < req.size()) {
    const std::size_t start = pos + 2;
    const std::size_t end = req.find("\r\n", start);
    if (end == std::string::npos || end == start) break;
    const char* line = req.data() + start;
    const std::size_t n = end - start;
    const std::size_t colon = req.find(':', start);
    if (colon != std::string::npos && colon < end) {
      std::string value = req.substr(colon + 1, end - colon - 1);
      while (!value.empty() && value.front() == ' ') value.erase(0, 1);
      while (!value.empty() && value.back() == ' ') value.pop_back();
      if (iequal_prefix(line, n, "sec-websocket-key:")) key = value;
      if (iequal_prefix(line, n, "sec-websocket-version:")) version = value == "13";
      if (iequal_prefix(line, n, "upgrade:")) {
        std::string v = value;
        for (char& ch : v) ch = char(std::tolower(static_cast<unsigned char>(ch)));
        upgrade = v == "websocket";
      }
    }
    pos = end;
  }
  return upgrade && version && key.size() >= 16 && key.size() <= 64;
}

Status WebSocketServer::open(const sockaddr_in& address) {
  close();
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) return Status::error("websocket: cannot create a socket");
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0 || ::listen(listen_fd_, 8) != 0) {
    const int e = errno;
    close();
    return Status::error("websocket: cannot listen on " + address_text(address) + ": " + std::strerror(e));
  }
  return Status::ok();
}

void WebSocketServer::close() noexcept {
  for (Client& c : clients_)
    if (c.fd >= 0) {
      ::close(c.fd);
      c = Client{};
    }
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = -1;
}

sockaddr_in WebSocketServer::local_address() const noexcept {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &n);
  return a;
}

void WebSocketServer::drop(Client& c) noexcept {
  if (c.fd >= 0) ::close(c.fd);
  c.fd = -1;
  c.open = false;
  c.used = 0;
  ++dropped_;
  ++generation_;
}

int WebSocketServer::open_clients() const noexcept {
  int n = 0;
  for (const Client& c : clients_) n += c.open ? 1 : 0;
  return n;
}

void WebSocketServer::descriptors(std::vector<int>& out) const {
  if (listen_fd_ >= 0) out.push_back(listen_fd_);
  for (const Client& c : clients_)
    if (c.fd >= 0) out.push_back(c.fd);
}

bool WebSocketServer::send_all(Client& c, const std::uint8_t* data, std::size_t size) noexcept {
  const ssize_t n = ::send(c.fd, data, size, MSG_NOSIGNAL | MSG_DONTWAIT);
  if (n != static_cast<ssize_t>(size)) {
    drop(c);  // a partial frame cannot be resumed without a queue: the slow client goes
    return false;
  }
  return true;
}

void WebSocketServer::read_frames(Client& c) noexcept {
  for (;;) {
    const ssize_t n = ::recv(c.fd, c.buffer.data() + c.used, c.buffer.size() - c.used, MSG_DONTWAIT);
    if (n == 0) {
      drop(c);
      return;
    }
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) drop(c);
      return;
    }
    c.used += std::size_t(n);
    // Whole client frames (always masked, RFC 6455 section 5.3).
    for (;;) {
      if (c.used < 2) break;
      const std::uint8_t* b = reinterpret_cast<const std::uint8_t*>(c.buffer.data());
      const int opcode = b[0] & 0x0f;
      const bool masked = (b[1] & 0x80) != 0;
      std::size_t len = b[1] & 0x7f, head = 2;
      if (len == 126) {
        if (c.used < 4) break;
        len = (std::size_t(b[2]) << 8) | b[3];
        head = 4;
      } else if (len == 127) {
        drop(c);  // nothing the viewer sends is that long
        return;
      }
      if (!masked || head + 4 + len > c.buffer.size()) {
        drop(c);
        return;
      }
      if (c.used < head + 4 + len) break;
      std::uint8_t payload[125];
      const std::size_t keep = len < sizeof payload ? len : sizeof payload;
      for (std::size_t i = 0; i < keep; ++i) payload[i] = b[head + 4 + i] ^ b[head + (i % 4)];
      const std::size_t frame = head + 4 + len;
      std::memmove(c.buffer.data(), c.buffer.data() + frame, c.used - frame);
      c.used -= frame;
      if (opcode == 0x8) {  // close: answer and go
        const std::uint8_t bye[2] = {0x88, 0x00};
        ::send(c.fd, bye, 2, MSG_NOSIGNAL | MSG_DONTWAIT);
        drop(c);
        --dropped_;  // a clean close is not a drop
        return;
      }
      if (opcode == 0x9 && len <= 125) {  // ping: pong with the same payload
        std::uint8_t pong[127] = {0x8a, std::uint8_t(len)};
        std::memcpy(pong + 2, payload, keep);
        if (!send_all(c, pong, 2 + keep)) return;
      }
    }
  }
}

int WebSocketServer::poll() noexcept {
  if (listen_fd_ < 0) return -1;
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) break;
    Client* slot = nullptr;
    for (Client& c : clients_)
      if (c.fd < 0 && !slot) slot = &c;
    if (!slot) {
      ::close(fd);
      ++dropped_;
      continue;
    }
    const int one = 1, buf = 1 << 20;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
    *slot = Client{};
    slot->fd = fd;
    ++generation_;
  }
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    Client& c = clients_[i];
    if (c.fd < 0) continue;
    if (c.open) {
      read_frames(c);
      continue;
    }
    const ssize_t n = ::recv(c.fd, c.buffer.data() + c.used, c.buffer.size() - 1 - c.used, MSG_DONTWAIT);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
      drop(c);
      continue;
    }
    if (n > 0) c.used += std::size_t(n);
    c.buffer[c.used] = '\0';
    const char* end = std::strstr(c.buffer.data(), "\r\n\r\n");
    if (!end) {
      if (c.used >= c.buffer.size() - 1) drop(c);  // a request larger than 4 KiB
      continue;
    }
    std::string key;
    if (!parse_websocket_request(c.buffer.data(), std::size_t(end - c.buffer.data()) + 4, key)) {
      static const char bad[] = "HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\nConnection: close\r\n\r\n";
      ::send(c.fd, bad, sizeof bad - 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      drop(c);
      continue;
    }
    const std::string reply = "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                              "Sec-WebSocket-Accept: " + websocket_accept(key) + "\r\n\r\n";
    const std::size_t rest = c.used - (std::size_t(end - c.buffer.data()) + 4);
    std::memmove(c.buffer.data(), end + 4, rest);
    c.used = rest;
    if (!send_all(c, reinterpret_cast<const std::uint8_t*>(reply.data()), reply.size())) continue;
    c.open = true;
    return int(i);
  }
  return -1;
}

void WebSocketServer::send_text(const char* text, std::size_t size, int client) noexcept {
  std::uint8_t head[10];
  std::size_t h = 2;
  head[0] = 0x81;  // FIN, text
  if (size < 126) {
    head[1] = std::uint8_t(size);
  } else if (size < 65536) {
    head[1] = 126;
    head[2] = std::uint8_t(size >> 8);
    head[3] = std::uint8_t(size);
    h = 4;
  } else {
    head[1] = 127;
    for (int k = 0; k < 8; ++k) head[2 + k] = std::uint8_t(std::uint64_t(size) >> (56 - 8 * k));
    h = 10;
  }
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    Client& c = clients_[i];
    if (!c.open || (client >= 0 && std::size_t(client) != i)) continue;
    iovec parts[2] = {{head, h}, {const_cast<char*>(text), size}};
    msghdr m{};
    m.msg_iov = parts;
    m.msg_iovlen = 2;
    const ssize_t n = ::sendmsg(c.fd, &m, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n != static_cast<ssize_t>(h + size)) drop(c);
    else ++sent_;
  }
}

}  // namespace deixis::service
