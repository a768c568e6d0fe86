#pragma once
// deixisd: one site's daemon (service/README.md). It takes the local user's
// tracking from its source, retargets it into each remote site's room (one
// AvatarDriver per remote site: the retargeting runs where the user is,
// which knows the user's target; the remote room comes over the link), sends
// the avatar's frames to each site, and plays the remote users' avatars to
// the local renderer (UDP) and the viewer (WebSocket). A control socket
// takes JSON lines. One thread; run_once() is one turn of the event loop.
// After start-up and the first frames, a turn allocates nothing unless a
// control request, a room change or a connection arrives.
#include <memory>
#include <string>
#include <vector>

#include <poll.h>

#include "../../scene/correspondence.hpp"
#include "../../scene/target_inference.hpp"
#include "../link/link.hpp"
#include "../link/room_packet.hpp"
#include "avatar_driver.hpp"
#include "config.hpp"
#include "metrics.hpp"
#include "pose_packet.hpp"
#include "remote_avatar.hpp"
#include "render_packet.hpp"
#include "websocket.hpp"

namespace deixis::cli {
struct SessionFrame;
}

namespace deixis::service {

class DeviceSource;

class ControlServer;

class Daemon : public LinkHandler {
 public:
  Daemon();
  ~Daemon() override;

  /// Opens every socket, loads the model and the session; nothing runs yet.
  Status start(const DaemonConfig& config);
  /// One turn: waits at most `max_wait_s` for input, then does what is due.
  void run_once(double max_wait_s) noexcept;
  /// Until request_stop() (or SIGTERM through the flags in deixisd.cpp).
  void stop() noexcept;
  /// Applies a new configuration's room, user, targets and playback settings;
  /// link, source and output addresses need a restart (refused with a message).
  Status reload(const DaemonConfig& config);

  /// A control request (one JSON object); the reply is one JSON object.
  std::string handle_control(const std::string& line);
  /// The status and metrics as JSON (the control socket's `status`).
  std::string status_json() const;
  /// One log line of metrics.
  std::string metrics_line() const;

  const DaemonMetrics& metrics() const noexcept { return metrics_; }
  const Link& link() const noexcept { return link_; }
  const DaemonConfig& config() const noexcept { return config_; }
  bool replay_finished() const noexcept;
  /// The devices source (null for the others), for its counts and tests.
  const DeviceSource* device_source() const noexcept { return device_source_.get(); }
  std::uint64_t replay_position() const noexcept { return replay_next_; }
  sockaddr_in websocket_address() const noexcept { return websocket_.local_address(); }

  // LinkHandler
  void on_connected(int peer) override;
  void on_disconnected(int peer) override;
  void on_packet(int peer, std::uint8_t channel, const std::uint8_t* data, std::size_t size) override;

 private:
  struct Peer {
    bool have_room = false;
    RoomMessage room;
    bool have_hello = false;
    Hello hello;
    AvatarDriver driver;
    bool driver_ready = false;
    RootFrame driver_avatar_root;
    scene::Correspondence correspondence;
    scene::TargetInference inference;
    bool inference_ready = false;
    RemoteAvatar remote;
    std::uint64_t render_sequence = 0;
    bool announced = false;  ///< its skeleton went to the viewer
  };
  struct Target {
    enum class Kind { none, object, point } kind = Kind::none;
    std::string object_id;
    Eigen::Vector3f point_world = Eigen::Vector3f::Zero();
  };

  void process_sample(const TrackingSample_world& user, double source_time_s, std::uint64_t frame,
                      const Eigen::Vector3f* session_user_target, const Eigen::Vector3f* session_avatar_target) noexcept;
  void poll_source(double now) noexcept;
  void output_tick(double now) noexcept;
  void emit(int peer, const AvatarFrame& f, AvatarState state, double now) noexcept;
  void send_room(int peer);
  void send_hello(int peer);
  void room_changed();
  Status configure_driver(int peer);
  void configure_idle(int peer);
  void announce_skeleton(int peer, int client);
  bool all_drivers_ready() const noexcept;
  void rebuild_pollfds();
  RetargeterConfig retarget_config(const RootFrame& avatar_root) const;
  void avatar_targets(int peer, const TrackingSample_world& user, double source_time_s, Eigen::Vector3f& user_target,
                      Eigen::Vector3f& avatar_target) noexcept;

  DaemonConfig config_;
  std::shared_ptr<const ModelWeights> model_;
  Link link_;
  std::vector<Peer> peers_;
  DaemonMetrics metrics_;
  scene::Room room_;
  std::uint64_t room_revision_ = 1;
  std::uint64_t hello_sequence_ = 0, room_sequence_ = 0, motion_sequence_ = 0;
  bool user_root_set_ = false;
  RootFrame user_root_;
  Target target_;

  // Sources.
  std::vector<cli::SessionFrame>* session_ = nullptr;
  std::unique_ptr<std::vector<cli::SessionFrame>> session_storage_;
  bool replay_started_ = false;
  double replay_start_ = 0.0;
  std::uint64_t replay_next_ = 0;
  double replay_time_offset_ = 0.0;         ///< looping: added to the session's times, one pass after another
  std::uint64_t replay_frame_offset_ = 0;
  UdpSocket pose_socket_;
  std::uint64_t last_pose_sequence_ = 0;
  std::unique_ptr<DeviceSource> device_source_;  ///< null unless source.type is devices
  bool device_source_started_ = false;
  struct DeviceFrames;
  std::unique_ptr<DeviceFrames> device_frames_;

  // Outputs.
  UdpSocket render_socket_;
  WebSocketServer websocket_;
  double next_tick_ = 0.0;
  std::unique_ptr<ControlServer> control_;

  std::vector<pollfd> pollfds_;
  bool pollfds_dirty_ = true;
  std::uint64_t websocket_generation_ = 0;
  double started_at_ = 0.0, cpu_at_start_ = 0.0;
  double next_metrics_log_ = 0.0;
  LatencyHistogram output_latency_;
  alignas(16) std::uint8_t packet_[2048];
  char json_[8192];
};

}  // namespace deixis::service
