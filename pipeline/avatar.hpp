#pragma once
// The avatar pipeline: one object per avatar that owns the Retargeter (the
// network, engine/), the IK job and its pose (ik/), and is the only code
// that knows both. It takes the user's tracking at any rate, each source with
// its own time stamp, resamples it to the network's 30 fps (positions
// interpolated, rotations slerped: the network sees what a 30 fps session
// would show it), and gives the avatar's pose at any display time,
// interpolated between network frames.
//
// Latency: network frame k (time t_k) runs as soon as every source has a
// sample at or after t_k. pose_at(t) interpolates between the two network
// frames around t and holds the newest one for t beyond it (no
// extrapolation), so a renderer that asks for `latest_network_time()` or
// earlier always gets an interpolated pose; asking for "now" shows the
// avatar up to one network frame (33 ms) plus the tracking's own delay
// behind the user.
//
// This header is light on purpose (Eigen's Core and Geometry, no network, no
// IK): the heavy template code is compiled once, in pipeline/avatar.cpp
// (in libdeixis, or added to an engine's build as its one implementation
// unit). Errors: Status/Result at creation; per-call AvatarStatus codes after
// it. After create(), no call allocates, locks or throws. One Avatar per
// thread; one model shared by any number of avatars and threads.
#include <array>
#include <cstdint>
#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../features/handedness.hpp"
#include "../features/pose.hpp"
#include "../features/scale.hpp"
#include "../io/status.hpp"

namespace deixis {

struct ModelWeights;  // engine/model.hpp
struct NetworkFrame;  // pipeline/network_frame.hpp
namespace ik {
struct Skeleton;  // ik/skeleton.hpp
}

/// The coordinate convention of every pose, point and root the caller gives
/// and receives. Inside, everything is the model's.
enum class Convention {
  model,   ///< the model's and Unity's: left-handed, x right, y up, z forward, metres
  openxr,  ///< OpenXR, OpenVR, SteamVR: right-handed, x right, y up, -z forward, metres
  unreal,  ///< Unreal: left-handed, x forward, y right, z up, centimetres
};

/// Where a person stands in their room, in the caller's convention: the
/// root's origin (the eyes of the standing person) and heading as that
/// engine measures it, degrees: model/Unity yaw about +y, 0 facing +z, 90
/// facing +x; OpenXR about +y counter-clockwise seen from above, 0 facing
/// -z; Unreal yaw about +z, 0 facing +x, 90 facing +y.
struct RootPlacement {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  float yaw_deg = 0.0f;
};

enum class IkSolver { ccd, fabrik };  ///< ik/README.md: CCD is the steadier, FABRIK the faster

/// Set once per avatar. Plain value type with safe defaults.
struct AvatarSettings {
  Convention convention = Convention::model;
  float user_height_m = 1.70f;    ///< 0.5 .. 2.5
  float avatar_height_m = 0.0f;   ///< 0: the user's
  Hand user_hand = Hand::right;   ///< the pointing hand; the avatar points with the same hand
  ActionMode mode = ActionMode::automatic;
  /// True: the user's root is calibrated from the first head sample (its
  /// position and heading, as a standing user); false: `user_root`.
  bool calibrate_user_root = true;
  RootPlacement user_root;
  RootPlacement avatar_root;
  IkSolver ik_solver = IkSolver::ccd;
  /// Target switches glide over this many network frames (0: a step, as
  /// the official code feeds it). engine/target_transition.hpp.
  int transition_frames = 15;
  double network_rate_hz = 30.0;  ///< the model's; other rates are refused
  /// A source that has fallen this far behind the others is held at its
  /// last sample (status source_held) so the avatar keeps moving.
  double max_source_lag_s = 0.2;

  /// Ok, or which field is out of range.
  Status validate() const;
};

/// Per-call results. Anything but `ok`/`source_held` left the avatar as it was.
enum class AvatarStatus {
  ok,
  source_held,         ///< a frame ran with one source held at its last sample
  no_pose_yet,         ///< pose_at before the first network frame
  rejected_non_finite, ///< a NaN or infinity in a sample or target: that sample was dropped
  rejected_time,       ///< a sample older than its source's last one (or a non-finite time): dropped
  rejected_bad_input,  ///< a rotation that is not a unit quaternion (within 1 %): dropped
  ik_failed,           ///< the IK refused a frame: the last pose stands
};
const char* avatar_status_name(AvatarStatus s) noexcept;

/// New tracking samples for one step(). Each source is optional (has_*), in
/// the settings' convention, in the user's room, with its own time stamp
/// (seconds on any clock shared by the three sources, increasing).
struct TrackingInput {
  bool has_head = false;
  double head_time_s = 0.0;
  Pose head_world;  ///< between the eyes; forward = where the face looks
  bool has_wrist = false;
  double wrist_time_s = 0.0;
  Pose wrist_world;  ///< the pointing hand's wrist (hand frame: fingers along right, up out of the back)
  bool has_fingertip = false;
  double fingertip_time_s = 0.0;
  Eigen::Vector3f fingertip_world = Eigen::Vector3f::Zero();  ///< index fingertip
};

inline constexpr int kAvatarMaxJoints = 32;  ///< = ik::kMaxJoints

/// The avatar at one display time, in the settings' convention, in the
/// avatar's room. Caller-owned, fixed size: entries past joint_count unused.
/// Joint local rotations are relative to the parent joint (the first joint:
/// to the avatar's root frame), identity = the skeleton's rest pose.
struct AvatarPose {
  double time_s = 0.0;  ///< the display time asked for
  Pose head_world;
  Pose wrist_world;
  Eigen::Vector3f fingertip_world = Eigen::Vector3f::Zero();
  DeicticAction action = DeicticAction::pointing;  ///< of the nearer network frame
  std::uint64_t network_frame = 0;                 ///< index of the later network frame used
  int joint_count = 0;
  std::array<Eigen::Quaternionf, kAvatarMaxJoints> joint_local_rotation;
  std::array<Eigen::Quaternionf, kAvatarMaxJoints> joint_world_rotation;
  std::array<Eigen::Vector3f, kAvatarMaxJoints> joint_world_position;
};

class Avatar {
 public:
  /// Builds the avatar (all memory is taken here). `model`: shared,
  /// read-only. `skeleton`: copied; null for the built-in adult skeleton at
  /// the avatar's height, pointing with the user's hand.
  static Result<std::unique_ptr<Avatar>> create(std::shared_ptr<const ModelWeights> model,
                                                const AvatarSettings& settings,
                                                const ik::Skeleton* skeleton = nullptr);
  ~Avatar();
  Avatar(const Avatar&) = delete;
  Avatar& operator=(const Avatar&) = delete;

  /// Takes new samples and the two targets (the user's in the user's room,
  /// the corresponding one in the avatar's room; caller convention), and
  /// runs every network frame that has become due. Targets apply to those
  /// frames. Returns the worst status of the call.
  AvatarStatus step(const TrackingInput& input, const Eigen::Vector3f& user_target_world,
                    const Eigen::Vector3f& avatar_target_world) noexcept;

  /// The avatar at `display_time_s` (same clock as the samples).
  AvatarStatus pose_at(double display_time_s, AvatarPose& out) const noexcept;

  /// Forgets all history (samples and network frames); settings stay.
  void reset() noexcept;

  std::uint64_t network_frames() const noexcept;  ///< run so far
  double latest_network_time() const noexcept;    ///< time of the newest network frame
  int joint_count() const noexcept;
  const char* joint_name(int joint) const noexcept;  ///< null out of range
  const AvatarSettings& settings() const noexcept;
  /// The skeleton the IK solves (model convention), owned by the Avatar.
  const ik::Skeleton& skeleton() const noexcept;
  /// The newest network frame as computed (engine output and IK pose, model
  /// convention); include pipeline/network_frame.hpp to read it. Valid
  /// until the next step().
  const NetworkFrame& latest_frame() const noexcept;

  struct Impl;

 private:
  friend void step_avatars(Avatar* const* avatars, const TrackingInput* inputs,
                           const Eigen::Vector3f* user_targets_world, const Eigen::Vector3f* avatar_targets_world,
                           AvatarStatus* statuses, int count) noexcept;
  explicit Avatar(std::unique_ptr<Impl> impl) noexcept;
  Impl& impl() noexcept { return *impl_; }
  std::unique_ptr<Impl> impl_;
};

/// Avatar::step for `count` distinct avatars at once (a scene with many
/// remote people, a server): each takes its own input and targets, and
/// their network frames run together, one batched kernel call per frame
/// (engine/retargeter_batch.hpp), each avatar's IK after it. Each avatar
/// ends as its own step() would leave it, to float rounding (the batched
/// sums run in another order); statuses[i] is avatar i's worst status.
/// Avatars with another model than the first of a batch run in a batch of
/// their own. No allocation, no lock, nothing thrown.
void step_avatars(Avatar* const* avatars, const TrackingInput* inputs, const Eigen::Vector3f* user_targets_world,
                  const Eigen::Vector3f* avatar_targets_world, AvatarStatus* statuses, int count) noexcept;

/// The built-in model (trained by the project), decoded once per process
/// and shared. Never null.
std::shared_ptr<const ModelWeights> default_model();
/// A weights file, JSON or binary (told apart by content), or a weights
/// image in memory; errors name the source and the problem.
Result<std::shared_ptr<const ModelWeights>> load_model_file(const std::string& path);
Result<std::shared_ptr<const ModelWeights>> load_model_memory(const void* data, std::size_t size,
                                                              const std::string& source_name);

}  // namespace deixis
