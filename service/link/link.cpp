#include "link.hpp"

#include <arpa/inet.h>
#include <atomic>
#include <cstring>
#include <ctime>

#include <enet/enet.h>

#include "enet_pool.hpp"

namespace deixis::service {

std::uint64_t realtime_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return std::uint64_t(ts.tv_sec) * 1000000u + std::uint64_t(ts.tv_nsec) / 1000u;
}
std::uint64_t monotonic_ms() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::uint64_t(ts.tv_sec) * 1000u + std::uint64_t(ts.tv_nsec) / 1000000u;
}
double monotonic_s() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::uint64_t new_link_epoch() noexcept {
  static std::uint64_t last = 0;
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  std::uint64_t e = std::uint64_t(ts.tv_sec) * 1000000000u + std::uint64_t(ts.tv_nsec);
  if (e <= last) e = last + 1;
  last = e;
  return e;
}

namespace {

// ENet's intercept has no user pointer: the few links of a process register here.
constexpr int kMaxLinks = 16;
struct Registration {
  ENetHost* host = nullptr;
  Link* link = nullptr;
};
Registration g_links[kMaxLinks];

int ENET_CALLBACK intercept(ENetHost* host, ENetEvent*) {
  for (const Registration& r : g_links) {
    if (r.host == host) {
      sockaddr_in from{};
      from.sin_family = AF_INET;
      from.sin_addr.s_addr = host->receivedAddress.host;
      from.sin_port = htons(host->receivedAddress.port);
      return r.link->internal_source_ok(from) ? 0 : 1;
    }
  }
  return 1;
}

ENetAddress to_enet(const sockaddr_in& a) {
  ENetAddress e{};
  e.host = a.sin_addr.s_addr;  // both in network order
  e.port = ntohs(a.sin_port);
  return e;
}

bool same_enet(const ENetAddress& e, const sockaddr_in& a) {
  return e.host == a.sin_addr.s_addr && e.port == ntohs(a.sin_port);
}

}  // namespace

Link::Link() = default;
Link::~Link() { close(); }

void Link::close() noexcept {
  if (host_) {
    for (Peer& p : peers_)
      if (p.enet) enet_peer_disconnect_now(p.enet, 0);
    for (Registration& r : g_links)
      if (r.host == host_) r = Registration{};
    enet_host_destroy(host_);
    host_ = nullptr;
  }
  peers_.clear();
  public_.close();
}

Status Link::open(const LinkConfig& config) {
  close();
  if (!crypto_ready()) return Status::error("link: libsodium cannot start");
  if (!initialize_enet_with_pools()) return Status::error("link: ENet cannot start");
  if (config.peers.empty() || config.peers.size() > kMaxLinkPeers)
    return Status::error("link: " + std::to_string(config.peers.size()) + " peers; 1 to " +
                         std::to_string(kMaxLinkPeers) + " are served");
  config_ = config;
  site_ = config.site;
  key_ = derive_link_key(config.psk.data());
  epoch_ = new_link_epoch();
  Status s = public_.bind(config.listen);
  if (!s) return s.prefixed("link: ");

  ENetAddress any{};
  enet_address_set_host_ip(&any, "127.0.0.1");
  any.port = 0;
  host_ = enet_host_create(&any, config.peers.size() * 4 + 4, 2, 0, 0);
  if (!host_) return Status::error("link: cannot create the ENet host on loopback");
  // Below the datagram limit once sealed.
  host_->mtu = 1200;
  ENetAddress bound{};
  enet_socket_get_address(host_->socket, &bound);
  host_address_.sin_family = AF_INET;
  host_address_.sin_addr.s_addr = bound.host;
  if (host_address_.sin_addr.s_addr == 0) host_address_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  host_address_.sin_port = htons(bound.port);
  host_->intercept = intercept;
  bool registered = false;
  for (Registration& r : g_links) {
    if (!r.host) {
      r.host = host_;
      r.link = this;
      registered = true;
      break;
    }
  }
  if (!registered) return Status::error("link: more than 16 links in one process");

  peers_.resize(config.peers.size());
  for (std::size_t i = 0; i < config.peers.size(); ++i) {
    Peer& p = peers_[i];
    p.config = config.peers[i];
    if (p.config.site == site_) return Status::error("link: peer " + p.config.name + " has this site's own id");
    sockaddr_in lo{};
    lo.sin_family = AF_INET;
    lo.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    s = p.shim.bind(lo);
    if (!s) return s.prefixed("link: shim: ");
    s = p.shim.connect(host_address_);
    if (!s) return s.prefixed("link: shim: ");
    p.shim_address = p.shim.local_address();
    p.initiator = site_ < p.config.site;
  }
  return Status::ok();
}

bool Link::internal_source_ok(const sockaddr_in& from) noexcept {
  for (const Peer& p : peers_)
    if (same_address(p.shim_address, from)) return true;
  ++counters_.internal_foreign;
  return false;
}

int Link::peer_index(std::uint32_t site) const noexcept {
  for (std::size_t i = 0; i < peers_.size(); ++i)
    if (peers_[i].config.site == site) return int(i);
  return -1;
}

bool Link::connected(int peer) const noexcept {
  return peer >= 0 && peer < peer_count() && peers_[std::size_t(peer)].is_connected;
}

void Link::descriptors(std::vector<int>& out) const {
  out.clear();
  if (public_.is_open()) out.push_back(public_.fd());
  for (const Peer& p : peers_) out.push_back(p.shim.fd());
  if (host_) out.push_back(int(host_->socket));
}

int Link::peer_of_enet(const _ENetPeer* e) const noexcept {
  for (std::size_t i = 0; i < peers_.size(); ++i)
    if (peers_[i].enet == e) return int(i);
  return -1;
}

void Link::pump_network_in(LinkHandler& handler, std::uint64_t now_ms) noexcept {
  // Bounded per call so that a flood cannot starve the frame; the loop comes back at once.
  for (int n = 0; n < 4096; ++n) {
    sockaddr_in from{};
    const long got = public_.receive(in_, sizeof in_, from);
    if (got < 0) return;
    ++counters_.datagrams_in;
    counters_.bytes_in += std::uint64_t(got);
    int pi = -1;
    for (std::size_t i = 0; i < peers_.size(); ++i)
      if (same_address(peers_[i].config.address, from)) pi = int(i);
    if (pi < 0) {
      ++counters_.unknown_peer;
      continue;
    }
    Peer& p = peers_[std::size_t(pi)];
    DatagramHeader h;
    if (std::size_t(got) > kMaxDatagramBytes || !peek_datagram_header(in_, std::size_t(got), h)) {
      ++counters_.malformed;
      continue;
    }
    if (h.sender_site != p.config.site) {
      ++counters_.unknown_peer;
      continue;
    }
    if (h.receiver_site != site_) {
      ++counters_.malformed;
      continue;
    }
    std::size_t plain_size = 0;
    const OpenResult r = open_datagram(key_, in_, std::size_t(got), h, plain_, sizeof plain_, plain_size);
    if (r == OpenResult::malformed) {
      ++counters_.malformed;
      continue;
    }
    if (r == OpenResult::auth_failed) {
      ++counters_.auth_failed;
      continue;
    }
    const std::uint64_t previous_epoch = p.window.epoch();
    switch (p.window.accept(h.epoch, h.sequence)) {
      case ReplayWindow::Verdict::replayed: ++counters_.replayed; continue;
      case ReplayWindow::Verdict::stale_epoch:
      case ReplayWindow::Verdict::too_old: ++counters_.stale; continue;
      case ReplayWindow::Verdict::fresh_new_epoch:
        if (previous_epoch != 0) {
          // The peer restarted: its old ENet session is gone; start afresh now.
          ++counters_.peer_restarts;
          if (p.enet) {
            enet_peer_reset(p.enet);
            p.enet = nullptr;
          }
          if (p.is_connected) {
            p.is_connected = false;
            ++counters_.disconnects;
            handler.on_disconnected(pi);
          }
          p.next_connect_ms = now_ms;
        }
        break;
      case ReplayWindow::Verdict::fresh: break;
    }
    p.shim.send(plain_, plain_size);
  }
}

void Link::pump_shims_out() noexcept {
  for (Peer& p : peers_) {
    for (;;) {
      sockaddr_in from{};
      const long got = p.shim.receive(plain_, sizeof plain_, from);
      if (got < 0) break;
      if (std::size_t(got) + kDatagramOverhead > kMaxDatagramBytes) {
        ++counters_.send_failures;
        continue;
      }
      DatagramHeader h;
      h.sender_site = site_;
      h.receiver_site = p.config.site;
      h.epoch = epoch_;
      h.sequence = ++p.send_sequence;
      h.sent_us = realtime_us();
      std::uint8_t sealed[kMaxDatagramBytes];
      const std::size_t n = seal_datagram(key_, h, plain_, std::size_t(got), sealed, sizeof sealed);
      if (n == 0 || !public_.send_to(sealed, n, p.config.address)) {
        ++counters_.send_failures;
        continue;
      }
      ++counters_.datagrams_out;
      counters_.bytes_out += n;
    }
  }
}

void Link::connect_peer(Peer& p, std::uint64_t now_ms) noexcept {
  if (!p.initiator || p.enet || now_ms < p.next_connect_ms) return;
  const ENetAddress a = to_enet(p.shim_address);
  p.enet = enet_host_connect(host_, &a, 2, site_);
  p.next_connect_ms = now_ms + config_.reconnect_ms;
  if (p.enet) enet_peer_timeout(p.enet, 0, config_.peer_timeout_ms, config_.peer_timeout_ms);
}

void Link::run_enet(LinkHandler& handler, std::uint64_t now_ms) noexcept {
  ENetEvent ev;
  while (enet_host_service(host_, &ev, 0) > 0) {
    switch (ev.type) {
      case ENET_EVENT_TYPE_CONNECT: {
        int pi = -1;
        for (std::size_t i = 0; i < peers_.size(); ++i)
          if (same_enet(ev.peer->address, peers_[i].shim_address)) pi = int(i);
        if (pi < 0) {
          enet_peer_reset(ev.peer);
          break;
        }
        Peer& p = peers_[std::size_t(pi)];
        if (p.enet && p.enet != ev.peer) enet_peer_reset(p.enet);  // a stale session of a restarted peer
        p.enet = ev.peer;
        enet_peer_timeout(p.enet, 0, config_.peer_timeout_ms, config_.peer_timeout_ms);
        // ENet times a peer out when its list of unacknowledged reliable
        // commands has not emptied for the timeout; pings every 250 ms under
        // loss and jitter keep that list from emptying (false timeouts): 1 s.
        enet_peer_ping_interval(p.enet, 1000);
        // The throttle would drop unreliable motion under RTT variance; the receiver copes with loss itself.
        enet_peer_throttle_configure(p.enet, 5000, ENET_PEER_PACKET_THROTTLE_SCALE, 0);
        p.is_connected = true;
        ++counters_.connects;
        handler.on_connected(pi);
        break;
      }
      case ENET_EVENT_TYPE_DISCONNECT: {
        const int pi = peer_of_enet(ev.peer);
        if (pi < 0) break;
        Peer& p = peers_[std::size_t(pi)];
        p.enet = nullptr;
        p.next_connect_ms = now_ms + config_.reconnect_ms;
        if (p.is_connected) {
          p.is_connected = false;
          ++counters_.disconnects;
          handler.on_disconnected(pi);
        }
        break;
      }
      case ENET_EVENT_TYPE_RECEIVE: {
        const int pi = peer_of_enet(ev.peer);
        if (pi >= 0 && peers_[std::size_t(pi)].is_connected)
          handler.on_packet(pi, ev.channelID, ev.packet->data, ev.packet->dataLength);
        enet_packet_destroy(ev.packet);
        break;
      }
      case ENET_EVENT_TYPE_NONE: break;
    }
  }
}

void Link::poll(LinkHandler& handler, std::uint64_t now_ms) noexcept {
  if (!host_) return;
  last_now_ms_ = now_ms;
  pump_network_in(handler, now_ms);
  for (Peer& p : peers_) connect_peer(p, now_ms);
  run_enet(handler, now_ms);
  pump_shims_out();
}

bool Link::send(int peer, std::uint8_t channel, const std::uint8_t* data, std::size_t size) noexcept {
  if (!connected(peer)) return false;
  Peer& p = peers_[std::size_t(peer)];
  // Motion: unsequenced, so that a frame overtaken by the next still arrives and
  // the receiver's playback buffer puts it in its place; the rest reliable, in order.
  const enet_uint32 flags = channel == 0 ? ENET_PACKET_FLAG_UNSEQUENCED : ENET_PACKET_FLAG_RELIABLE;
  ENetPacket* packet = enet_packet_create(data, size, flags);
  if (!packet) return false;
  if (enet_peer_send(p.enet, channel, packet) != 0) {
    enet_packet_destroy(packet);
    return false;
  }
  return true;
}

void Link::flush() noexcept {
  if (!host_) return;
  enet_host_flush(host_);
  pump_shims_out();
}

}  // namespace deixis::service
