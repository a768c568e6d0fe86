#include "daemon.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "../../cli/session_csv.hpp"
#include "../../ik/default_skeleton.hpp"
#include "../../ik/pose.hpp"
#include "../../scene/room_json.hpp"
#include "../../weights/default_model.hpp"
#include "../../weights/load.hpp"
#if DEIXIS_SERVICE_DEVICES
#include "../../pipeline/tracking_frame_input.hpp"
#include "device_source.hpp"
#endif

namespace deixis::service {

// The control socket: a Unix stream socket, one JSON object per line each way.
class ControlServer {
 public:
  ~ControlServer() { close(); }
  Status open(const std::string& path) {
    path_ = path;
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) return Status::error("control: cannot create a socket");
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    ::unlink(path.c_str());  // a stale socket of an earlier run
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 4) != 0) {
      const int e = errno;
      close();
      return Status::error("control: cannot listen on " + path + ": " + std::strerror(e));
    }
    ::chmod(path.c_str(), 0600);
    return Status::ok();
  }
  void close() {
    for (Client& c : clients_) ::close(c.fd);
    clients_.clear();
    if (fd_ >= 0) {
      ::close(fd_);
      ::unlink(path_.c_str());
    }
    fd_ = -1;
  }
  /// Returns true when the set of descriptors changed.
  bool poll(Daemon& d) {
    bool changed = false;
    for (;;) {
      const int c = ::accept4(fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (c < 0) break;
      if (clients_.size() >= 8) {
        ::close(c);
        continue;
      }
      clients_.push_back(Client{c, {}});
      changed = true;
    }
    for (std::size_t i = 0; i < clients_.size();) {
      Client& c = clients_[i];
      bool gone = false;
      char buf[4096];
      for (;;) {
        const ssize_t n = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
          gone = true;
          break;
        }
        if (n < 0) break;
        c.pending.append(buf, std::size_t(n));
        if (c.pending.size() > (std::size_t(1) << 20)) {
          reply(c, R"({"ok":false,"error":"request line longer than 1 MiB"})");
          gone = true;
          break;
        }
      }
      std::size_t nl;
      while (!gone && (nl = c.pending.find('\n')) != std::string::npos) {
        const std::string line = c.pending.substr(0, nl);
        c.pending.erase(0, nl + 1);
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        reply(c, d.handle_control(line));
      }
      if (gone) {
        ::close(c.fd);
        clients_.erase(clients_.begin() + long(i));
        changed = true;
      } else {
        ++i;
      }
    }
    return changed;
  }
  void descriptors(std::vector<int>& out) const {
    if (fd_ >= 0) out.push_back(fd_);
    for (const Client& c : clients_) out.push_back(c.fd);
  }

 private:
  struct Client {
    int fd;
    std::string pending;
  };
  static void reply(Client& c, const std::string& text) {
    const std::string line = text + "\n";
    // Replies are short; a client that does not read them loses them.
    (void)::send(c.fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  }
  std::string path_;
  int fd_ = -1;
  std::vector<Client> clients_;
};

namespace {
using nlohmann::json;

json vec_json(const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); }
}  // namespace

#if DEIXIS_SERVICE_DEVICES
// The devices source's frames into the daemon, converted by the one bridge
// from the devices to the pipeline (tracking space -> model convention);
// complete frames only.
struct Daemon::DeviceFrames final : TrackingFrameSink {
  Daemon* daemon = nullptr;
  void on_frame(const devices::TrackingFrame& f) noexcept override {
    if (!f.head_valid || !f.wrist_valid) return;
    const TrackingInput in = tracking_input_from(f, Convention::model);
    TrackingSample_world user;
    user.head_position = in.head_world.position;
    user.head_rotation = in.head_world.rotation;
    user.hand_position = in.wrist_world.position;
    user.hand_rotation = in.wrist_world.rotation;
    user.fingertip_position = in.fingertip_world;
    daemon->process_sample(user, f.time_s, f.index, nullptr, nullptr);
  }
};
#else
struct Daemon::DeviceFrames {};
class DeviceSource {};  // this build has no device drivers (DEIXIS_BUILD_DEVICES=OFF)
#endif

Daemon::Daemon() = default;
Daemon::~Daemon() { stop(); }

void Daemon::stop() noexcept {
  link_.close();
  if (control_) control_->close();
  websocket_.close();
}

RetargeterConfig Daemon::retarget_config(const RootFrame& avatar_root) const {
  RetargeterConfig rc;
  rc.user_root_world = user_root_;
  rc.avatar_root_world = avatar_root;
  rc.user_scale = scale_from_height(config_.user.height_m);
  rc.avatar_scale = scale_from_height(config_.user.avatar_height_m);
  rc.mode = config_.user.mode;
  rc.user_hand = config_.user.hand;
  // Inferred targets arrive after the motion starts; a glide would delay them further (as deixis retarget).
  if (config_.targets == TargetSource::inferred) rc.target_transition.transition_frames = 0;
  return rc;
}

Status Daemon::start(const DaemonConfig& config) {
  config_ = config;
  room_ = config.room;
  started_at_ = monotonic_s();
  cpu_at_start_ = process_cpu_s();
#if !DEIXIS_SERVICE_DEVICES
  if (config.source.type == SourceType::devices)
    return Status::error(config.path + ": source.type 'devices': this deixisd was built without the device drivers "
                         "(DEIXIS_BUILD_DEVICES=OFF); use udp or replay");
#endif

  const weights::LoadResult loaded =
      config.weights_path.empty() ? weights::load_default_model() : weights::load_weights_file(config.weights_path);
  if (!loaded) return Status::error(config.path + ": weights: " + loaded.error);
  model_ = loaded.model;

  if (config.source.type == SourceType::replay) {
    session_storage_ = std::make_unique<std::vector<cli::SessionFrame>>();
    std::string error;
    if (!cli::read_session_csv(config.source.path, *session_storage_, error))
      return Status::error(config.path + ": source.path: " + error);
    session_ = session_storage_.get();
  } else if (config.source.type == SourceType::udp) {
    Status s = pose_socket_.bind(config.source.listen);
    if (!s) return s.prefixed(config.path + ": source.listen: ");
  }
#if DEIXIS_SERVICE_DEVICES
  if (config.source.type == SourceType::devices) {
    DeviceSourceConfig dc;
    dc.head_serial = config.source.head_serial;
    dc.wrist_serial = config.source.wrist_serial;
    dc.stations = config.source.stations;
    dc.capture = config.source.capture;
    dc.speed = config.source.speed;
    dc.head_offset.position = config.source.head_offset_position;
    dc.head_offset.rotation = config.source.head_offset_rotation;
    dc.wrist_offset.position = config.source.wrist_offset_position;
    dc.wrist_offset.rotation = config.source.wrist_offset_rotation;
    device_source_ = std::make_unique<DeviceSource>();
    Status s = device_source_->open(dc);
    if (!s) return s.prefixed(config.path + ": source.");
    device_frames_ = std::make_unique<DeviceFrames>();
    device_frames_->daemon = this;
  }
#endif
  device_source_started_ = false;
  if (!config.user.root_from_first_frame) {
    user_root_ = config.user.root_world;
    user_root_set_ = true;
  }

  peers_.clear();
  peers_.resize(config.link.peers.size());
  for (Peer& p : peers_) {
    PlaybackSettings ps;
    ps.delay_s = config.output.delay_ms / 1000.0;
    ps.hold_s = config.output.hold_ms / 1000.0;
    ps.fade_s = config.output.fade_ms / 1000.0;
    p.remote.set_settings(ps);
  }
  Status s = link_.open(config.link);
  if (!s) return s.prefixed(config.path + ": ");
  if (config.output.udp_enabled) {
    sockaddr_in any{};
    any.sin_family = AF_INET;
    any.sin_addr = config.output.udp.sin_addr;  // same interface as the renderer
    s = render_socket_.bind(any);
    if (!s) return s.prefixed(config.path + ": output.udp: ");
  }
  if (config.output.websocket_enabled) {
    s = websocket_.open(config.output.websocket);
    if (!s) return s.prefixed(config.path + ": output.websocket: ");
  }
  if (!config.control_path.empty()) {
    control_ = std::make_unique<ControlServer>();
    s = control_->open(config.control_path);
    if (!s) return s.prefixed(config.path + ": ");
  }
  next_tick_ = monotonic_s();
  next_metrics_log_ = monotonic_s() + config.metrics_log_s;
  pollfds_.reserve(64);
  pollfds_dirty_ = true;
  return Status::ok();
}

Status Daemon::reload(const DaemonConfig& c) {
  const auto same_addr = [](const sockaddr_in& a, const sockaddr_in& b) { return same_address(a, b); };
  if (c.site != config_.site || !same_addr(c.link.listen, config_.link.listen) ||
      c.link.peers.size() != config_.link.peers.size() || c.source.type != config_.source.type ||
      c.source.path != config_.source.path || c.control_path != config_.control_path ||
      c.output.udp_enabled != config_.output.udp_enabled || c.output.websocket_enabled != config_.output.websocket_enabled)
    return Status::error(c.path + ": site, link, source, control or output addresses changed: restart deixisd for those");
  for (std::size_t i = 0; i < c.link.peers.size(); ++i)
    if (c.link.peers[i].site != config_.link.peers[i].site || !same_addr(c.link.peers[i].address, config_.link.peers[i].address))
      return Status::error(c.path + ": link.peers changed: restart deixisd for that");
  const bool user_changed = c.user.height_m != config_.user.height_m || c.user.avatar_height_m != config_.user.avatar_height_m ||
                            c.user.hand != config_.user.hand || c.user.mode != config_.user.mode;
  const std::string key_path = config_.path;
  config_.user = c.user;
  config_.targets = c.targets;
  config_.output.rate_hz = c.output.rate_hz;
  config_.output.delay_ms = c.output.delay_ms;
  config_.output.hold_ms = c.output.hold_ms;
  config_.output.fade_ms = c.output.fade_ms;
  config_.placements = c.placements;
  config_.metrics_log_s = c.metrics_log_s;
  for (Peer& p : peers_) {
    PlaybackSettings ps;
    ps.delay_s = c.output.delay_ms / 1000.0;
    ps.hold_s = c.output.hold_ms / 1000.0;
    ps.fade_s = c.output.fade_ms / 1000.0;
    p.remote.set_settings(ps);
  }
  room_ = c.room;
  room_changed();
  if (user_changed)
    for (std::size_t i = 0; i < peers_.size(); ++i)
      if (peers_[i].driver_ready) configure_driver(int(i));
  return Status::ok();
}

bool Daemon::replay_finished() const noexcept {
#if DEIXIS_SERVICE_DEVICES
  if (device_source_) return device_source_->finished();
#endif
  return session_ && !config_.source.loop && replay_next_ >= session_->size();
}

bool Daemon::all_drivers_ready() const noexcept {
  for (const Peer& p : peers_)
    if (!p.driver_ready) return false;
  return true;
}

Status Daemon::configure_driver(int peer) {
  Peer& p = peers_[std::size_t(peer)];
  if (!p.have_room || !user_root_set_) return Status::ok();
  AvatarDriverSetup setup;
  setup.model = model_;
  p.driver_avatar_root = p.room.placement_for(config_.site);
  setup.retarget = retarget_config(p.driver_avatar_root);
  setup.avatar_height_m = config_.user.avatar_height_m;
  setup.fabrik = config_.ik_fabrik;
  Status s = p.driver.configure(setup);
  p.driver_ready = s.is_ok();
  // The peer's room as seen by this user's avatar: placed where the avatar stands.
  scene::Room avatar_room = p.room.room;
  avatar_room.placement_world = p.driver_avatar_root;
  scene::Room user_room = room_;
  user_room.placement_world = user_root_;
  p.correspondence.build(user_room, avatar_room);
  if (config_.targets == TargetSource::inferred) {
    scene::InferenceSettings is;
    is.hand = config_.user.hand;
    is.user_scale = scale_from_height(config_.user.height_m);
    const Status si = p.inference.configure(is, user_room, avatar_room);
    p.inference_ready = si.is_ok();
    if (!si) s = si;
  }
  if (!s) std::fprintf(stderr, "deixisd: peer %u: %s\n", unsigned(config_.link.peers[std::size_t(peer)].site), s.message().c_str());
  return s;
}

void Daemon::configure_idle(int peer) {
  Peer& p = peers_[std::size_t(peer)];
  if (!p.have_hello) return;
  const std::uint32_t site = config_.link.peers[std::size_t(peer)].site;
  RootFrame where = room_.placement_world;
  for (const AvatarPlacement& a : config_.placements)
    if (a.site == site) where = a.root_world;
  const ik::Skeleton sk = ik::default_skeleton(p.hello.avatar_height_m, p.hello.hand);
  AvatarFrame idle;
  idle.user_site = site;
  idle.root_world.position = where.origin_world;
  idle.root_world.rotation = where.orientation_world();
  if (sk.valid) {
    ik::SkeletonPose rest;
    ik::forward_kinematics(sk, where, rest);
    idle.head_world.position = rest.position_world[std::size_t(sk.head)];
    idle.head_world.rotation = idle.root_world.rotation;
    idle.hand_world.position = rest.position_world[std::size_t(sk.wrist)];
    idle.hand_world.rotation = idle.root_world.rotation;
    idle.tip_world = rest.position_world[std::size_t(sk.tip)];
    idle.ik_tip_world = idle.tip_world;
    idle.ik_head_world = idle.head_world.position;
    idle.joint_count = std::uint8_t(sk.joint_count);
  }
  p.remote.set_idle(idle);
}

void Daemon::announce_skeleton(int peer, int client) {
  Peer& p = peers_[std::size_t(peer)];
  if (!p.have_hello || !websocket_.is_open()) return;
  const ik::Skeleton sk = ik::default_skeleton(p.hello.avatar_height_m, p.hello.hand);
  json j;
  j["v"] = kJsonVersion;
  j["type"] = "skeleton";
  j["site"] = p.hello.site;
  j["name"] = p.hello.name;
  j["hand"] = hand_name(p.hello.hand);
  j["height_m"] = p.hello.avatar_height_m;
  json joints = json::array();
  for (int k = 0; k < sk.joint_count; ++k)
    joints.push_back({{"name", sk.names[std::size_t(k)]}, {"parent", sk.parent[std::size_t(k)]},
                      {"offset", vec_json(sk.offset_parent[std::size_t(k)])}});
  j["joints"] = joints;
  const std::string text = j.dump();
  websocket_.send_text(text.data(), text.size(), client);
  p.announced = true;
}

void Daemon::send_hello(int peer) {
  Hello h;
  h.site = config_.site;
  std::snprintf(h.name, sizeof h.name, "%s", config_.name.c_str());
  h.avatar_height_m = config_.user.avatar_height_m;
  h.hand = config_.user.hand;
  h.joint_count = std::uint8_t(ik::default_skeleton(h.avatar_height_m, h.hand).joint_count);
  const std::size_t n = encode_hello(h, ++hello_sequence_, realtime_us(), packet_, sizeof packet_);
  if (n) link_.send(peer, kChannelReliable, packet_, n);
}

void Daemon::send_room(int peer) {
  RoomMessage m;
  m.site = config_.site;
  m.revision = room_revision_;
  m.room = room_;
  m.placements = config_.placements;
  const std::vector<std::uint8_t> bytes = encode_room(m, ++room_sequence_, realtime_us());
  if (bytes.empty()) {
    std::fprintf(stderr, "deixisd: the room does not fit one room packet; not sent\n");
    return;
  }
  link_.send(peer, kChannelReliable, bytes.data(), bytes.size());
}

void Daemon::room_changed() {
  ++room_revision_;
  for (std::size_t i = 0; i < peers_.size(); ++i) {
    if (link_.connected(int(i))) send_room(int(i));
    if (peers_[i].driver_ready) configure_driver(int(i));  // the correspondence follows the room
    configure_idle(int(i));
  }
  link_.flush();
}

void Daemon::on_connected(int peer) {
  std::fprintf(stderr, "deixisd: site %u: connected to %s (site %u)\n", unsigned(config_.site),
               config_.link.peers[std::size_t(peer)].name.c_str(), unsigned(config_.link.peers[std::size_t(peer)].site));
  send_hello(peer);
  send_room(peer);
  link_.flush();
}

void Daemon::on_disconnected(int peer) {
  std::fprintf(stderr, "deixisd: site %u: lost %s (site %u); its avatar holds, then fades\n", unsigned(config_.site),
               config_.link.peers[std::size_t(peer)].name.c_str(), unsigned(config_.link.peers[std::size_t(peer)].site));
}

void Daemon::on_packet(int peer, std::uint8_t channel, const std::uint8_t* data, std::size_t size) {
  PacketHeader h;
  const std::uint32_t site = config_.link.peers[std::size_t(peer)].site;
  if (!decode_header(data, size, h)) {
    ++metrics_.packets_malformed;
    return;
  }
  Peer& p = peers_[std::size_t(peer)];
  if (h.type == PacketType::motion && channel == kChannelMotion) {
    AvatarFrame f;
    if (!decode_motion(data, size, f) || f.user_site != site) {
      ++metrics_.packets_malformed;
      return;
    }
    ++metrics_.motion_received;
    const double now = monotonic_s();
    if (!p.remote.push(f, now)) {
      ++metrics_.motion_late;
      return;
    }
    metrics_.latency.add(double(realtime_us()) - double(f.input_us));
    if (config_.output.rate_hz <= 0.0) emit(peer, f, AvatarState::live, now);
    return;
  }
  if (channel != kChannelReliable) {
    ++metrics_.packets_malformed;
    return;
  }
  if (h.type == PacketType::hello) {
    Hello hello;
    if (!decode_hello(data, size, hello) || hello.site != site) {
      ++metrics_.packets_malformed;
      return;
    }
    p.hello = hello;
    p.have_hello = true;
    configure_idle(peer);
    announce_skeleton(peer, -1);
  } else if (h.type == PacketType::room) {
    RoomMessage m;
    const Status s = decode_room(data, size, m);
    if (!s || m.site != site) {
      ++metrics_.rooms_refused;
      std::fprintf(stderr, "deixisd: site %u's room refused: %s\n", unsigned(site),
                   s ? "sent under another site's id" : s.message().c_str());
      return;
    }
    ++metrics_.rooms_received;
    const bool placement_moved = !p.have_room || !(m.placement_for(config_.site).origin_world ==
                                                       p.room.placement_for(config_.site).origin_world &&
                                                   m.placement_for(config_.site).yaw == p.room.placement_for(config_.site).yaw);
    p.room = std::move(m);
    p.have_room = true;
    if (placement_moved || !p.driver_ready) {
      configure_driver(peer);
    } else {
      scene::Room avatar_room = p.room.room;
      avatar_room.placement_world = p.driver_avatar_root;
      scene::Room user_room = room_;
      user_room.placement_world = user_root_;
      p.correspondence.build(user_room, avatar_room);
      if (p.inference_ready) p.inference.set_rooms(user_room, avatar_room);
    }
  } else {
    ++metrics_.packets_malformed;
  }
}

void Daemon::avatar_targets(int peer, const TrackingSample_world& user, double source_time_s,
                            Eigen::Vector3f& user_target, Eigen::Vector3f& avatar_target) noexcept {
  Peer& p = peers_[std::size_t(peer)];
  const RootFrame& ar = p.driver_avatar_root;
  if (config_.targets == TargetSource::inferred && p.inference_ready) {
    Pose head;
    head.position = user.head_position;
    head.rotation = user.head_rotation;
    // On the source's clock, as `deixis retarget` infers: a replay at any speed infers as recorded.
    const scene::InferredTarget& t = p.inference.update(source_time_s, head, user.fingertip_position);
    user_target = t.user_target_world;
    avatar_target = t.avatar_target_world;
    return;
  }
  if (target_.kind == Target::Kind::object) {
    const int ui = room_.find(target_.object_id);
    if (ui >= 0) {
      user_target = room_.objects[std::size_t(ui)].position_world;
      const scene::ObjectMatch m = p.correspondence.match(ui);
      if (m.avatar_object >= 0) {
        avatar_target = p.room.room.objects[std::size_t(m.avatar_object)].position_world;
        return;
      }
      avatar_target = scene::same_place_for_avatar(user_root_, ar, user_target);
      return;
    }
  }
  if (target_.kind == Target::Kind::point) {
    user_target = target_.point_world;
  } else {
    // No target: straight ahead of the user, 2 m out at eye height.
    user_target = user_root_.point_to_world(Eigen::Vector3f(0.0f, 0.0f, 2.0f));
  }
  avatar_target = scene::same_place_for_avatar(user_root_, ar, user_target);
}

void Daemon::process_sample(const TrackingSample_world& user, double source_time_s, std::uint64_t frame,
                            const Eigen::Vector3f* session_user_target,
                            const Eigen::Vector3f* session_avatar_target) noexcept {
  ++metrics_.samples_in;
  if (!user_root_set_) {
    // As `deixis retarget`: the first frame's head position and heading (start-up: drivers are built here).
    user_root_ = calibrate_root(user.head_position, user.head_rotation);
    user_root_set_ = true;
    for (std::size_t i = 0; i < peers_.size(); ++i) configure_driver(int(i));
  }
  const double now = monotonic_s();
  const std::uint64_t input_us = realtime_us();
  // Every peer's avatar of this user in one call: their network frames run
  // batched (step_avatars), each one's IK after it.
  constexpr std::size_t kMaxPeers = kMaxLinkPeers;
  Avatar* avatars[kMaxPeers];
  TrackingInput inputs[kMaxPeers];
  Eigen::Vector3f user_targets[kMaxPeers], avatar_targets_world[kMaxPeers];
  AvatarStatus statuses[kMaxPeers];
  int peer_of[kMaxPeers];
  int stepping = 0;
  for (std::size_t i = 0; i < peers_.size() && i < kMaxPeers; ++i) {
    Peer& p = peers_[i];
    if (!p.driver_ready || p.driver.avatar() == nullptr) continue;
    const int k = stepping++;
    if (session_user_target && session_avatar_target) {
      user_targets[k] = *session_user_target;
      avatar_targets_world[k] = *session_avatar_target;
    } else {
      avatar_targets(int(i), user, source_time_s, user_targets[k], avatar_targets_world[k]);
    }
    avatars[k] = p.driver.avatar();
    inputs[k] = AvatarDriver::input_at(source_time_s, user);
    peer_of[k] = int(i);
  }
  step_avatars(avatars, inputs, user_targets, avatar_targets_world, statuses, stepping);
  bool sent = false;
  for (int k = 0; k < stepping; ++k) {
    const std::size_t i = std::size_t(peer_of[k]);
    Peer& p = peers_[i];
    AvatarFrame f;
    if (!p.driver.take_frame(statuses[k], f)) continue;  // refused, or no network frame due yet
    f.user_site = config_.site;
    f.frame = frame;
    f.sample_time_s = now;
    f.source_time_s = source_time_s;
    f.input_us = input_us;
    // The driver runs while the peer is away, so that the windows stay whole.
    if (!link_.connected(int(i))) continue;
    const std::size_t n = encode_motion(f, ++motion_sequence_, realtime_us(), packet_, sizeof packet_);
    if (n && link_.send(int(i), kChannelMotion, packet_, n)) {
      ++metrics_.motion_sent;
      sent = true;
    }
  }
  if (sent) link_.flush();
}

void Daemon::poll_source(double now) noexcept {
#if DEIXIS_SERVICE_DEVICES
  if (device_source_) {
    // A capture starts once every peer's room is in and its link is up, as a replay does.
    if (!device_source_started_) {
      if (device_source_->is_capture())
        for (std::size_t i = 0; i < peers_.size(); ++i)
          if (!peers_[i].have_room || !link_.connected(int(i))) return;
      device_source_->start(now);
      device_source_started_ = true;
    }
    device_source_->poll(now, *device_frames_);
    return;
  }
#endif
  if (session_) {
    // A replay starts once every peer's room is in, so that it is retargeted from its first frame.
    if (!replay_started_) {
      if (!all_drivers_ready()) {
        if (!user_root_set_ && !session_->empty()) {
          // Calibrate now so that drivers can be built as soon as the rooms arrive.
          const cli::SessionFrame& f0 = session_->front();
          user_root_ = calibrate_root(f0.user.head_position, f0.user.head_rotation);
          user_root_set_ = true;
          for (std::size_t i = 0; i < peers_.size(); ++i) configure_driver(int(i));
        }
        if (!all_drivers_ready()) return;
      }
      replay_started_ = true;
      replay_start_ = now;
      replay_next_ = 0;
    }
    const std::size_t n = session_->size();
    for (int burst = 0; burst < 8; ++burst) {
      if (replay_next_ >= n) {
        if (!config_.source.loop) return;
        // The next pass goes on in source time (and frame numbers) one frame
        // after this one's end: an Avatar takes no time going back.
        replay_time_offset_ += session_->back().time - session_->front().time + 1.0 / 30.0;
        replay_frame_offset_ += std::uint64_t(session_->back().frame) + 1;
        replay_next_ = 0;
        replay_start_ = now;
      }
      const cli::SessionFrame& f = (*session_)[std::size_t(replay_next_)];
      if (config_.source.speed > 0.0) {
        const double due = replay_start_ + (f.time - session_->front().time) / config_.source.speed;
        if (now < due) return;
      } else if (burst > 0) {
        return;  // as fast as possible: one frame per turn, so that the link keeps up
      }
      ++replay_next_;
      if (config_.targets == TargetSource::session)
        process_sample(f.user, f.time + replay_time_offset_, std::uint64_t(f.frame) + replay_frame_offset_,
                       &f.user_target_world, &f.avatar_target_world);
      else
        process_sample(f.user, f.time + replay_time_offset_, std::uint64_t(f.frame) + replay_frame_offset_, nullptr,
                       nullptr);
    }
    return;
  }
  if (pose_socket_.is_open()) {
    for (int k = 0; k < 256; ++k) {
      sockaddr_in from{};
      const long got = pose_socket_.receive(packet_, sizeof packet_, from);
      if (got < 0) break;
      PoseSample s;
      if (std::size_t(got) > sizeof packet_ || !decode_pose_packet(packet_, std::size_t(got), s) ||
          s.sequence <= last_pose_sequence_) {
        ++metrics_.samples_refused;
        continue;
      }
      last_pose_sequence_ = s.sequence;
      if (s.has_target && config_.targets == TargetSource::control) {
        target_.kind = Target::Kind::point;
        target_.point_world = s.user_target_world;
      }
      process_sample(s.user, s.time_s, s.sequence, nullptr, nullptr);
    }
  }
}

void Daemon::emit(int peer, const AvatarFrame& f, AvatarState state, double now) noexcept {
  Peer& p = peers_[std::size_t(peer)];
  RenderFrame r;
  r.sequence = ++p.render_sequence;
  r.display_time_s = now;
  r.state = state;
  r.avatar = f;
  ++metrics_.frames_out;
  if (state == AvatarState::live) output_latency_.add(double(realtime_us()) - double(f.input_us));
  if (render_socket_.is_open()) {
    const std::size_t n = encode_render_packet(r, packet_, sizeof packet_);
    if (n) render_socket_.send_to(packet_, n, config_.output.udp);
  }
  if (websocket_.open_clients() > 0) {
    const std::size_t n = format_render_json(r, json_, sizeof json_);
    if (n) websocket_.send_text(json_, n);
  }
}

void Daemon::output_tick(double now) noexcept {
  if (config_.output.rate_hz <= 0.0) return;
  if (now < next_tick_) return;
  const double period = 1.0 / config_.output.rate_hz;
  next_tick_ += period;
  if (next_tick_ < now) next_tick_ = now + period;  // fell behind: skip, never burst
  for (std::size_t i = 0; i < peers_.size(); ++i) {
    Peer& p = peers_[i];
    if (!p.have_hello && p.remote.empty()) continue;
    AvatarFrame f;
    const AvatarState st = p.remote.sample(now, f);
    emit(int(i), f, st, now);
  }
}

void Daemon::rebuild_pollfds() {
  std::vector<int> fds;
  link_.descriptors(fds);
  if (pose_socket_.is_open()) fds.push_back(pose_socket_.fd());
  websocket_.descriptors(fds);
  if (control_) control_->descriptors(fds);
  pollfds_.clear();
  for (int fd : fds) pollfds_.push_back(pollfd{fd, POLLIN, 0});
  pollfds_dirty_ = false;
}

void Daemon::run_once(double max_wait_s) noexcept {
  if (pollfds_dirty_) rebuild_pollfds();
  double now = monotonic_s();
  double wait = max_wait_s;
  if (config_.output.rate_hz > 0.0) wait = std::min(wait, next_tick_ - now);
#if DEIXIS_SERVICE_DEVICES
  if (device_source_) wait = std::min(wait, device_source_->is_capture() ? device_source_->wait_s(now) : 0.001);
#endif
  if (session_ && replay_started_ && !replay_finished()) {
    if (config_.source.speed > 0.0 && replay_next_ < session_->size()) {
      const double due = replay_start_ + ((*session_)[std::size_t(replay_next_)].time - session_->front().time) /
                                             config_.source.speed;
      wait = std::min(wait, due - now);
    } else if (config_.source.speed <= 0.0) {
      wait = 0.0;
    }
  }
  wait = std::max(0.0, std::min(wait, 0.005));  // ENet wants regular service
  ::poll(pollfds_.data(), nfds_t(pollfds_.size()), int(std::ceil(wait * 1000.0)));

  now = monotonic_s();
  link_.poll(*this, monotonic_ms());
  poll_source(now);
  output_tick(monotonic_s());
  int client;
  while ((client = websocket_.poll()) >= 0) {
    for (std::size_t i = 0; i < peers_.size(); ++i) announce_skeleton(int(i), client);
    pollfds_dirty_ = true;
  }
  if (control_ && control_->poll(*this)) pollfds_dirty_ = true;
  if (websocket_.generation() != websocket_generation_) {
    websocket_generation_ = websocket_.generation();
    pollfds_dirty_ = true;
  }
  if (config_.metrics_log_s > 0.0 && now >= next_metrics_log_) {
    next_metrics_log_ = now + config_.metrics_log_s;
    const std::string line = metrics_line();
    std::fprintf(stderr, "deixisd: %s\n", line.c_str());
  }
}

std::string Daemon::metrics_line() const {
  const LinkCounters& c = link_.counters();
  const double wall = monotonic_s() - started_at_;
  const double cpu = process_cpu_s() - cpu_at_start_;
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "site %u: samples in %llu, motion sent %llu received %llu, frames out %llu; dropped: unknown peer %llu, "
                "malformed %llu, auth %llu, replayed %llu, stale %llu, packets %llu, late %llu; latency p50 %.0f us p99 %.0f us "
                "(output p50 %.0f us p99 %.0f us); cpu %.2f %%",
                unsigned(config_.site), static_cast<unsigned long long>(metrics_.samples_in),
                static_cast<unsigned long long>(metrics_.motion_sent), static_cast<unsigned long long>(metrics_.motion_received),
                static_cast<unsigned long long>(metrics_.frames_out), static_cast<unsigned long long>(c.unknown_peer),
                static_cast<unsigned long long>(c.malformed), static_cast<unsigned long long>(c.auth_failed),
                static_cast<unsigned long long>(c.replayed), static_cast<unsigned long long>(c.stale),
                static_cast<unsigned long long>(metrics_.packets_malformed),
                static_cast<unsigned long long>(metrics_.motion_late), metrics_.latency.quantile_us(0.5),
                metrics_.latency.quantile_us(0.99), output_latency_.quantile_us(0.5), output_latency_.quantile_us(0.99),
                wall > 0 ? 100.0 * cpu / wall : 0.0);
  return buf;
}

std::string Daemon::status_json() const {
  const LinkCounters& c = link_.counters();
  json j;
  j["ok"] = true;
  j["v"] = 1;
  j["site"] = config_.site;
  j["name"] = config_.name;
  json peers = json::array();
  for (std::size_t i = 0; i < peers_.size(); ++i) {
    const Peer& p = peers_[i];
    peers.push_back({{"site", config_.link.peers[i].site},
                     {"name", config_.link.peers[i].name},
                     {"connected", link_.connected(int(i))},
                     {"room_received", p.have_room},
                     {"retargeting", p.driver_ready},
                     {"frames_received", p.remote.received()}});
  }
  j["peers"] = peers;
  const double wall = monotonic_s() - started_at_;
  const double cpu = process_cpu_s() - cpu_at_start_;
  j["metrics"] = {
      {"samples_in", metrics_.samples_in},
      {"samples_refused", metrics_.samples_refused},
      {"samples_failed", metrics_.samples_failed},
      {"motion_sent", metrics_.motion_sent},
      {"motion_received", metrics_.motion_received},
      {"frames_out", metrics_.frames_out},
      {"rooms_received", metrics_.rooms_received},
      {"rooms_refused", metrics_.rooms_refused},
      {"replay_frame", replay_next_},
      {"replay_finished", replay_finished()},
      {"drops",
       {{"unknown_peer", c.unknown_peer},
        {"malformed_datagram", c.malformed},
        {"auth_failed", c.auth_failed},
        {"replayed", c.replayed},
        {"stale", c.stale},
        {"internal_foreign", c.internal_foreign},
        {"malformed_packet", metrics_.packets_malformed},
        {"late", metrics_.motion_late}}},
      {"link",
       {{"datagrams_in", c.datagrams_in},
        {"datagrams_out", c.datagrams_out},
        {"connects", c.connects},
        {"disconnects", c.disconnects},
        {"peer_restarts", c.peer_restarts}}},
      {"latency_us",
       {{"count", metrics_.latency.count()},
        {"p50", metrics_.latency.quantile_us(0.5)},
        {"p99", metrics_.latency.quantile_us(0.99)}}},
      {"output_latency_us",
       {{"count", output_latency_.count()},
        {"p50", output_latency_.quantile_us(0.5)},
        {"p99", output_latency_.quantile_us(0.99)}}},
      {"cpu_percent", wall > 0 ? 100.0 * cpu / wall : 0.0},
      {"cpu_s", cpu},
      {"uptime_s", wall}};
  return j.dump();
}

std::string Daemon::handle_control(const std::string& line) {
  ++metrics_.control_requests;
  const auto fail = [&](const std::string& why) {
    ++metrics_.control_errors;
    return json({{"ok", false}, {"error", why}}).dump();
  };
  const json req = json::parse(line, nullptr, false);
  if (req.is_discarded() || !req.is_object()) return fail("not a JSON object");
  if (!req.contains("cmd") || !req["cmd"].is_string()) return fail("cmd: missing or not a string");
  const std::string cmd = req["cmd"].get<std::string>();
  const auto vec3 = [](const json& a, Eigen::Vector3f& out) {
    if (!a.is_array() || a.size() != 3) return false;
    for (int k = 0; k < 3; ++k) {
      if (!a[std::size_t(k)].is_number()) return false;
      const double v = a[std::size_t(k)].get<double>();
      if (!std::isfinite(v) || std::abs(v) > 1e4) return false;
      out(k) = float(v);
    }
    return true;
  };
  if (cmd == "status") return status_json();
  if (cmd == "set_target") {
    if (req.contains("object")) {
      if (!req["object"].is_string()) return fail("set_target: object must be a string (an object id)");
      const std::string id = req["object"].get<std::string>();
      if (room_.find(id) < 0) return fail("set_target: no object '" + id + "' in room '" + room_.name + "'");
      target_.kind = Target::Kind::object;
      target_.object_id = id;
    } else if (req.contains("point")) {
      Eigen::Vector3f p;
      if (!vec3(req["point"], p)) return fail("set_target: point must be [x, y, z] in metres, within 10 km");
      target_.kind = Target::Kind::point;
      target_.point_world = p;
    } else if (req.contains("clear")) {
      target_ = Target{};
    } else {
      return fail("set_target: needs object, point or clear");
    }
    return json({{"ok", true}}).dump();
  }
  if (cmd == "set_room") {
    if (!req.contains("room") || !req["room"].is_object()) return fail("set_room: room must be a deixis-room object");
    Result<scene::Room> r = scene::parse_room(req["room"].dump(), "set_room");
    if (!r) return fail(r.status.message());
    room_ = std::move(r.value);
    if (target_.kind == Target::Kind::object && room_.find(target_.object_id) < 0) target_ = Target{};
    room_changed();
    return json({{"ok", true}, {"revision", room_revision_}}).dump();
  }
  if (cmd == "move_object" || cmd == "remove_object") {
    if (!req.contains("id") || !req["id"].is_string()) return fail(cmd + ": id must be a string");
    const std::string id = req["id"].get<std::string>();
    Status s;
    if (cmd == "remove_object") {
      s = scene::remove_object(room_, id);
    } else {
      Eigen::Vector3f p;
      if (!req.contains("position") || !vec3(req["position"], p)) return fail("move_object: position must be [x, y, z]");
      const int i = room_.find(id);
      const Eigen::Quaternionf q = i >= 0 ? room_.objects[std::size_t(i)].box_world.rotation : Eigen::Quaternionf::Identity();
      s = scene::move_object(room_, id, p, q);
    }
    if (!s) return fail(s.message());
    room_changed();
    return json({{"ok", true}, {"revision", room_revision_}}).dump();
  }
  if (cmd == "set_heights") {
    UserConfig u = config_.user;
    for (const char* k : {"user_m", "avatar_m"}) {
      if (!req.contains(k)) continue;
      if (!req[k].is_number()) return fail(std::string("set_heights: ") + k + " must be a number");
      const double v = req[k].get<double>();
      if (!(v >= 0.5 && v <= 2.5)) return fail(std::string("set_heights: ") + k + " must be 0.5..2.5 m");
      (std::strcmp(k, "user_m") == 0 ? u.height_m : u.avatar_height_m) = float(v);
    }
    config_.user = u;
    for (std::size_t i = 0; i < peers_.size(); ++i) {
      if (peers_[i].driver_ready) configure_driver(int(i));
      if (link_.connected(int(i))) send_hello(int(i));
    }
    link_.flush();
    return json({{"ok", true}}).dump();
  }
  if (cmd == "set_handedness") {
    if (!req.contains("hand") || !req["hand"].is_string()) return fail("set_handedness: hand must be right or left");
    const std::string h = req["hand"].get<std::string>();
    if (h != "right" && h != "left") return fail("set_handedness: '" + h + "' is neither right nor left");
    config_.user.hand = h == "left" ? Hand::left : Hand::right;
    for (std::size_t i = 0; i < peers_.size(); ++i) {
      if (peers_[i].driver_ready) configure_driver(int(i));
      if (link_.connected(int(i))) send_hello(int(i));
    }
    link_.flush();
    return json({{"ok", true}}).dump();
  }
  return fail("unknown cmd '" + cmd + "' (status, set_target, set_room, move_object, remove_object, set_heights, set_handedness)");
}

}  // namespace deixis::service
