#pragma once
// The link between deixisd at different sites: one UDP port per site, every
// datagram sealed (seal.hpp), ENet inside for sequenced-unreliable motion and
// a reliable ordered channel (service/README.md "The link").
//
// ENet runs on a loopback-only socket and talks to one loopback "shim"
// socket per peer; the shim seals what ENet sends and opens what the network
// brings, so that ENet only ever sees authentic, fresh datagrams, and every
// datagram that is not is dropped and counted here: from an unknown address,
// malformed, failing authentication, replayed (or duplicated), from an older
// epoch of the peer. A peer that restarts (a newer epoch) is reconnected at
// once; one that goes quiet is timed out by ENet and reconnected when it
// returns. The lower site id initiates ENet connections.
//
// Single-threaded. After open(), poll() and send() allocate nothing from the
// heap (ENet draws on enet_pool.hpp).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "seal.hpp"
#include "udp_socket.hpp"

struct _ENetHost;
struct _ENetPeer;

namespace deixis::service {

struct LinkPeerConfig {
  std::uint32_t site = 0;
  std::string name;
  sockaddr_in address{};  ///< where the peer's link port is
};

/// The most peers one link serves (a mesh of up to 9 sites); deixisd's
/// configuration and its per-frame arrays are sized by it.
inline constexpr std::size_t kMaxLinkPeers = 8;

struct LinkConfig {
  std::uint32_t site = 0;
  sockaddr_in listen{};
  std::vector<LinkPeerConfig> peers;  ///< 1 to kMaxLinkPeers
  std::array<std::uint8_t, 32> psk{};
  std::uint32_t peer_timeout_ms = 5000;  ///< ENet declares a silent peer gone after this
  std::uint32_t reconnect_ms = 250;      ///< initiator's retry period while a peer is gone
};

/// Every datagram and packet the link refused, by cause, and what it passed.
struct LinkCounters {
  std::uint64_t datagrams_in = 0, datagrams_out = 0, bytes_in = 0, bytes_out = 0;
  std::uint64_t unknown_peer = 0;    ///< from an address no configured peer has, or a site id that does not match it
  std::uint64_t malformed = 0;       ///< bad magic, version, size, or addressed to another site
  std::uint64_t auth_failed = 0;     ///< wrong key or altered bytes
  std::uint64_t replayed = 0;        ///< a sequence already seen (a replay or a network duplicate)
  std::uint64_t stale = 0;           ///< older than the replay window, or from an earlier epoch
  std::uint64_t internal_foreign = 0;  ///< reached ENet's loopback port from anything but a shim
  std::uint64_t send_failures = 0;
  std::uint64_t peer_restarts = 0, connects = 0, disconnects = 0;
  std::uint64_t dropped_total() const noexcept {
    return unknown_peer + malformed + auth_failed + replayed + stale + internal_foreign;
  }
};

/// What the daemon does with the link's events. Called from poll().
class LinkHandler {
 public:
  virtual ~LinkHandler() = default;
  virtual void on_connected(int peer) = 0;
  virtual void on_disconnected(int peer) = 0;
  /// One ENet packet from an authenticated peer; the bytes are valid during the call only.
  virtual void on_packet(int peer, std::uint8_t channel, const std::uint8_t* data, std::size_t size) = 0;
};

class Link {
 public:
  Link();
  ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  Status open(const LinkConfig& config);
  void close() noexcept;

  /// Moves datagrams both ways and runs ENet; handler calls happen here.
  void poll(LinkHandler& handler, std::uint64_t now_ms) noexcept;
  /// Queues a packet; sent by the next poll() or flush(). False when the peer is not connected.
  bool send(int peer, std::uint8_t channel, const std::uint8_t* data, std::size_t size) noexcept;
  /// Sends what ENet has queued now (after a frame's packets).
  void flush() noexcept;

  bool connected(int peer) const noexcept;
  int peer_count() const noexcept { return static_cast<int>(peers_.size()); }
  int peer_index(std::uint32_t site) const noexcept;
  const LinkPeerConfig& peer_config(int peer) const { return peers_[std::size_t(peer)].config; }
  const LinkCounters& counters() const noexcept { return counters_; }
  std::uint64_t epoch() const noexcept { return epoch_; }
  /// Descriptors to wait on (public socket, shims, ENet's socket).
  void descriptors(std::vector<int>& out) const;
  sockaddr_in local_address() const noexcept { return public_.local_address(); }

  // Used by the ENet intercept callback.
  bool internal_source_ok(const sockaddr_in& from) noexcept;

 private:
  struct Peer {
    LinkPeerConfig config;
    UdpSocket shim;            ///< loopback; ENet's view of this peer
    sockaddr_in shim_address{};
    _ENetPeer* enet = nullptr;
    bool is_connected = false;
    bool initiator = false;    ///< our site id is the lower one
    std::uint64_t next_connect_ms = 0;
    std::uint64_t send_sequence = 0;
    ReplayWindow window;
  };
  void pump_network_in(LinkHandler& handler, std::uint64_t now_ms) noexcept;
  void pump_shims_out() noexcept;
  void run_enet(LinkHandler& handler, std::uint64_t now_ms) noexcept;
  void connect_peer(Peer& p, std::uint64_t now_ms) noexcept;
  int peer_of_enet(const _ENetPeer* e) const noexcept;

  std::uint32_t site_ = 0;
  LinkKey key_;
  std::uint64_t epoch_ = 0;
  UdpSocket public_;
  _ENetHost* host_ = nullptr;
  sockaddr_in host_address_{};
  std::vector<Peer> peers_;
  LinkConfig config_;
  LinkCounters counters_;
  std::uint64_t last_now_ms_ = 0;
  alignas(16) std::uint8_t in_[kMaxDatagramBytes + 64];
  alignas(16) std::uint8_t plain_[kMaxDatagramBytes + 64];
};

/// A fresh epoch for this process: CLOCK_REALTIME in nanoseconds, made
/// strictly greater than any earlier one handed out in the process.
std::uint64_t new_link_epoch() noexcept;
std::uint64_t realtime_us() noexcept;
std::uint64_t monotonic_ms() noexcept;
double monotonic_s() noexcept;

}  // namespace deixis::service
