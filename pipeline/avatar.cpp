// The Avatar pipeline's one implementation unit: the engine's and the IK's
// templates are compiled here, once.
#include "avatar.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "../engine/retargeter.hpp"
#include "../engine/retargeter_batch.hpp"
#include "../features/root_frame.hpp"
#include "../ik/default_skeleton.hpp"
#include "../ik/solver.hpp"
#include "../weights/default_model.hpp"
#include "../weights/load.hpp"
#include "convention_map.hpp"
#include "network_frame.hpp"

namespace deixis {
namespace {

static_assert(kAvatarMaxJoints == ik::kMaxJoints, "AvatarPose holds every joint of a skeleton");

/// Sample times within this of a network frame's time are that frame's
/// sample, used as is (a 30 fps session's own rows, printed times).
constexpr double kSnapSeconds = 1e-4;
/// More frames due in one step than this is a gap in the stream (a pause,
/// a clock jump): the history restarts there instead of running them all.
constexpr int kMaxFramesPerStep = 8;
constexpr int kSampleHistory = 64;
constexpr int kFrameHistory = 4;

bool unit_quaternion(const Eigen::Quaternionf& q) noexcept { return std::abs(q.norm() - 1.0f) <= 0.01f; }

/// One source's recent samples (model convention), oldest first, fixed size.
struct SampleRing {
  struct Timed {
    double t = 0.0;
    Pose pose;
  };
  std::array<Timed, kSampleHistory> items{};
  int count = 0, head = 0;  // head: index of the oldest

  void clear() noexcept { count = head = 0; }
  bool empty() const noexcept { return count == 0; }
  const Timed& at(int i) const noexcept { return items[static_cast<std::size_t>((head + i) % kSampleHistory)]; }
  const Timed& newest() const noexcept { return at(count - 1); }
  const Timed& oldest() const noexcept { return at(0); }
  void push(double t, const Pose& p) noexcept {
    if (count == kSampleHistory) {
      head = (head + 1) % kSampleHistory;
      --count;
    }
    items[static_cast<std::size_t>((head + count) % kSampleHistory)] = Timed{t, p};
    ++count;
  }
  /// The pose at time t: a sample within kSnapSeconds as is; otherwise
  /// interpolated between the samples around t; held at the ends.
  Pose sample(double t) const noexcept {
    if (t <= oldest().t + kSnapSeconds) return oldest().pose;
    for (int i = count - 1; i >= 0; --i) {
      const Timed& a = at(i);
      if (std::abs(a.t - t) <= kSnapSeconds) return a.pose;
      if (a.t < t) {
        if (i + 1 >= count) return a.pose;  // beyond the newest: held
        const Timed& b = at(i + 1);
        return interpolate(a.pose, b.pose, static_cast<float>((t - a.t) / (b.t - a.t)));
      }
    }
    return oldest().pose;
  }
};

}  // namespace

const char* avatar_status_name(AvatarStatus s) noexcept {
  switch (s) {
    case AvatarStatus::ok: return "ok";
    case AvatarStatus::source_held: return "source_held";
    case AvatarStatus::no_pose_yet: return "no_pose_yet";
    case AvatarStatus::rejected_non_finite: return "rejected_non_finite";
    case AvatarStatus::rejected_time: return "rejected_time";
    case AvatarStatus::rejected_bad_input: return "rejected_bad_input";
    case AvatarStatus::ik_failed: return "ik_failed";
  }
  return "unknown";
}

Status AvatarSettings::validate() const {
  const auto bad = [](const std::string& w) { return Status::error("avatar settings: " + w); };
  if (convention != Convention::model && convention != Convention::openxr && convention != Convention::unreal)
    return bad("convention is not one of model, openxr, unreal");
  if (!(user_height_m >= 0.5f && user_height_m <= 2.5f)) return bad("user_height_m is outside 0.5 .. 2.5 m");
  if (!(avatar_height_m == 0.0f || (avatar_height_m >= 0.5f && avatar_height_m <= 2.5f)))
    return bad("avatar_height_m is outside 0.5 .. 2.5 m (0: the user's)");
  if (user_hand != Hand::right && user_hand != Hand::left) return bad("user_hand is neither right nor left");
  if (mode != ActionMode::pointing && mode != ActionMode::touching && mode != ActionMode::automatic)
    return bad("mode is not one of pointing, touching, automatic");
  const float max_coordinate = convention == Convention::unreal ? 1e7f : 1e5f;
  const auto root_ok = [&](const RootPlacement& r) {
    return r.position.allFinite() && r.position.cwiseAbs().maxCoeff() <= max_coordinate && std::isfinite(r.yaw_deg);
  };
  if (!calibrate_user_root && !root_ok(user_root)) return bad("user_root is not finite (or beyond 100 km)");
  if (!root_ok(avatar_root)) return bad("avatar_root is not finite (or beyond 100 km)");
  if (ik_solver != IkSolver::ccd && ik_solver != IkSolver::fabrik) return bad("ik_solver is neither ccd nor fabrik");
  if (!(transition_frames >= 0 && transition_frames <= 300)) return bad("transition_frames is outside 0 .. 300");
  if (!(std::abs(network_rate_hz - 30.0) < 1e-9)) return bad("network_rate_hz must be 30 (the model's rate)");
  if (!(max_source_lag_s > 0.0 && max_source_lag_s <= 10.0)) return bad("max_source_lag_s is outside (0, 10] s");
  return Status::ok();
}

struct Avatar::Impl {
  AvatarSettings settings;
  std::shared_ptr<const ModelWeights> model;
  RetargeterConfig config;  // model convention
  Retargeter retargeter;
  ik::Skeleton skeleton;
  ik::IkJob job;
  ik::SkeletonPose ik_pose;  // the IK's warm start and output
  SampleRing head, wrist, tip;
  bool grid_started = false;
  bool root_calibrated = false;
  double t0 = 0.0;
  std::uint64_t next_index = 0;
  std::uint64_t serial = 0;
  std::array<NetworkFrame, kFrameHistory> frames{};
  int frame_count = 0, newest = -1;

  Impl(std::shared_ptr<const ModelWeights> m, const AvatarSettings& s, const RetargeterConfig& c)
      : settings(s), model(std::move(m)), config(c), retargeter(model, c) {}

  double frame_time(std::uint64_t k) const noexcept { return t0 + static_cast<double>(k) / settings.network_rate_hz; }

  const NetworkFrame& frame(int age) const noexcept {  // age 0: newest
    return frames[static_cast<std::size_t>((newest - age + kFrameHistory) % kFrameHistory)];
  }

  void reset_history() noexcept {
    head.clear();
    wrist.clear();
    tip.clear();
    grid_started = false;
    next_index = 0;
    frame_count = 0;
    newest = -1;
    retargeter.reset();
    ik_pose = ik::SkeletonPose();
    if (settings.calibrate_user_root) root_calibrated = false;
  }

  /// The user's tracking at network frame k, resampled from the sources
  /// (the first frame calibrates the user's root when asked to).
  TrackingSample_world prepare_frame(std::uint64_t k) noexcept {
    const double t = frame_time(k);
    const Pose h = head.sample(t), w = wrist.sample(t), f = tip.sample(t);
    if (!root_calibrated) {
      config.user_root_world = calibrate_root(h.position, h.rotation);
      retargeter.reconfigure(config);
      root_calibrated = true;
    }
    TrackingSample_world user;
    user.head_position = h.position;
    user.head_rotation = h.rotation;
    user.hand_position = w.position;
    user.hand_rotation = w.rotation;
    user.fingertip_position = f.position;
    return user;
  }

  /// Network frame k after the network ran (its status `network`): the
  /// frame's record and its IK.
  AvatarStatus finish_frame(std::uint64_t k, bool held, const TrackingSample_world& user,
                            StepStatus network) noexcept {
    if (network != StepStatus::ok) return AvatarStatus::rejected_non_finite;
    const int slot = (newest + 1) % kFrameHistory;
    NetworkFrame& out = frames[static_cast<std::size_t>(slot)];
    const NetworkFrame* previous = frame_count > 0 ? &frame(0) : nullptr;
    out.serial = ++serial;
    out.index = k;
    out.time_s = frame_time(k);
    out.user = user;
    out.effectors = retargeter.effectors();
    out.source_held = held;
    job.effectors = out.effectors.root;
    out.ik_ok = job.Run();
    if (out.ik_ok) {
      out.pose = ik_pose;
    } else if (previous) {
      out.pose = previous->pose;
    }
    newest = slot;
    frame_count = std::min(frame_count + 1, kFrameHistory);
    return out.ik_ok ? (held ? AvatarStatus::source_held : AvatarStatus::ok) : AvatarStatus::ik_failed;
  }

  // step() in pieces, so that step_avatars() can run many avatars' network
  // frames in one batched call.

  /// The call's samples and targets (model convention into *_model); false
  /// when no network frame can run in this call.
  bool take_input(const TrackingInput& in, const Eigen::Vector3f& user_target_world,
                  const Eigen::Vector3f& avatar_target_world, AvatarStatus& worst, Eigen::Vector3f& user_target_model,
                  Eigen::Vector3f& avatar_target_model) noexcept;
  /// Whether network frame next_index is due (every source has a sample at
  /// or after it, or is held); after kMaxFramesPerStep frames in one call, a
  /// gap: the grid restarts near the newest samples, once. `run` and
  /// `restarted` carry the call's count between frames.
  bool frame_due(int& run, bool& restarted, bool& held) noexcept;
};

void note_status(AvatarStatus& worst, AvatarStatus s) noexcept {
  if (s != AvatarStatus::ok && (worst == AvatarStatus::ok || worst == AvatarStatus::source_held)) worst = s;
}


Avatar::Avatar(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
Avatar::~Avatar() = default;

Result<std::unique_ptr<Avatar>> Avatar::create(std::shared_ptr<const ModelWeights> model,
                                               const AvatarSettings& settings, const ik::Skeleton* skeleton) {
  Result<std::unique_ptr<Avatar>> r;
  if (!model) {
    r.status = Status::error("avatar: no model (load one, or use default_model())");
    return r;
  }
  if (Status s = settings.validate(); !s) {
    r.status = s;
    return r;
  }
  const float avatar_height = settings.avatar_height_m > 0.0f ? settings.avatar_height_m : settings.user_height_m;
  RetargeterConfig config;
  config.user_root_world = settings.calibrate_user_root ? RootFrame{} : root_to_model(settings.user_root, settings.convention);
  config.avatar_root_world = root_to_model(settings.avatar_root, settings.convention);
  config.user_scale = scale_from_height(settings.user_height_m);
  config.avatar_scale = scale_from_height(avatar_height);
  config.mode = settings.mode;
  config.user_hand = settings.user_hand;
  config.target_transition.transition_frames = settings.transition_frames;
  const char* why = nullptr;
  if (!config.validate(&why)) {
    r.status = Status::error(std::string("avatar settings: ") + why);
    return r;
  }

  auto impl = std::make_unique<Impl>(std::move(model), settings, config);
  impl->root_calibrated = !settings.calibrate_user_root;
  if (skeleton) {
    if (!skeleton->valid) {
      r.status = Status::error("avatar: the skeleton given is not built (ik/skeleton.hpp build_skeleton)");
      return r;
    }
    impl->skeleton = *skeleton;
  } else {
    impl->skeleton = ik::default_skeleton(avatar_height, settings.user_hand);
  }
  ik::IkJob& job = impl->job;
  job.skeleton = &impl->skeleton;
  job.root = config.avatar_root_world;
  job.settings.algorithm = settings.ik_solver == IkSolver::fabrik ? ik::Algorithm::fabrik : ik::Algorithm::ccd;
  job.warm_start = &impl->ik_pose;
  job.output = &impl->ik_pose;
  if (!job.Validate(&why)) {
    r.status = Status::error(std::string("avatar: the IK job is not valid: ") + why);
    return r;
  }
  r.value.reset(new Avatar(std::move(impl)));
  return r;
}

bool Avatar::Impl::take_input(const TrackingInput& in, const Eigen::Vector3f& user_target_world,
                              const Eigen::Vector3f& avatar_target_world, AvatarStatus& worst,
                              Eigen::Vector3f& user_target_model, Eigen::Vector3f& avatar_target_model) noexcept {
  const Convention c = settings.convention;
  const auto take = [&](bool has, double t, const Pose& p_caller, SampleRing& ring) {
    if (!has) return;
    if (!std::isfinite(t) || (!ring.empty() && !(t > ring.newest().t))) return note_status(worst, AvatarStatus::rejected_time);
    if (!p_caller.all_finite()) return note_status(worst, AvatarStatus::rejected_non_finite);
    if (!unit_quaternion(p_caller.rotation)) return note_status(worst, AvatarStatus::rejected_bad_input);
    Pose p = pose_to_model(p_caller, c);
    p.rotation.normalize();
    if (c == Convention::model) p.rotation = p_caller.rotation;  // bit for bit with the engine called directly
    ring.push(t, p);
  };
  take(in.has_head, in.head_time_s, in.head_world, head);
  take(in.has_wrist, in.wrist_time_s, in.wrist_world, wrist);
  Pose fingertip;
  fingertip.position = in.fingertip_world;
  take(in.has_fingertip, in.fingertip_time_s, fingertip, tip);

  if (!user_target_world.allFinite() || !avatar_target_world.allFinite()) {
    note_status(worst, AvatarStatus::rejected_non_finite);
    return false;
  }
  user_target_model = point_to_model(user_target_world, c);
  avatar_target_model = point_to_model(avatar_target_world, c);

  if (head.empty() || wrist.empty() || tip.empty()) return false;
  if (!grid_started) {
    t0 = std::max({head.oldest().t, wrist.oldest().t, tip.oldest().t});
    grid_started = true;
    next_index = 0;
  }
  return true;
}

bool Avatar::Impl::frame_due(int& run, bool& restarted, bool& held) noexcept {
  const double newest_all = std::max({head.newest().t, wrist.newest().t, tip.newest().t});
  for (;;) {
    const double t = frame_time(next_index);
    const SampleRing* rings[3] = {&head, &wrist, &tip};
    bool due = true, any_ready = false;
    held = false;
    for (const SampleRing* ring : rings) {
      const double last = ring->newest().t;
      if (last >= t - kSnapSeconds) {
        any_ready = true;
      } else if (newest_all - last >= settings.max_source_lag_s) {
        held = true;
      } else {
        due = false;
      }
    }
    if (!due || !any_ready) return false;
    if (run < kMaxFramesPerStep) return true;
    if (restarted) return false;
    // A gap: restart the grid near the newest samples, with fresh windows.
    restarted = true;
    const double common = std::min({head.newest().t, wrist.newest().t, tip.newest().t});
    t0 = std::max(common, newest_all - 2.0 / settings.network_rate_hz);
    next_index = 0;
    frame_count = 0;
    newest = -1;
    retargeter.reset();
    run = 1;  // the restart counts as one of the call's frames, as it always has
  }
}

AvatarStatus Avatar::step(const TrackingInput& in, const Eigen::Vector3f& user_target_world,
                          const Eigen::Vector3f& avatar_target_world) noexcept {
  Impl& m = *impl_;
  AvatarStatus worst = AvatarStatus::ok;
  Eigen::Vector3f user_target, avatar_target;
  if (!m.take_input(in, user_target_world, avatar_target_world, worst, user_target, avatar_target)) return worst;
  int run = 0;
  bool restarted = false, held = false;
  while (m.frame_due(run, restarted, held)) {
    const TrackingSample_world user = m.prepare_frame(m.next_index);
    const StepStatus network = m.retargeter.step(user, user_target, avatar_target);
    note_status(worst, m.finish_frame(m.next_index, held, user, network));
    ++m.next_index;
    ++run;
  }
  return worst;
}

void step_avatars(Avatar* const* avatars, const TrackingInput* inputs, const Eigen::Vector3f* user_targets_world,
                  const Eigen::Vector3f* avatar_targets_world, AvatarStatus* statuses, int count) noexcept {
  // In groups of kGroup avatars (the loop state on the stack), frame by
  // frame: every avatar with a frame due prepares it, the network runs them
  // all in one batched call, each finishes its frame (IK); until none is due.
  constexpr int kGroup = 64;
  for (int g0 = 0; g0 < count; g0 += kGroup) {
    const int n = std::min(kGroup, count - g0);
    Eigen::Vector3f user_target[kGroup], avatar_target[kGroup];
    bool active[kGroup], restarted[kGroup], held[kGroup];
    int run[kGroup];
    for (int j = 0; j < n; ++j) {
      Avatar::Impl& m = avatars[g0 + j]->impl();
      statuses[g0 + j] = AvatarStatus::ok;
      active[j] = m.take_input(inputs[g0 + j], user_targets_world[g0 + j], avatar_targets_world[g0 + j],
                               statuses[g0 + j], user_target[j], avatar_target[j]);
      run[j] = 0;
      restarted[j] = false;
    }
    RetargeterBatch::Step steps[kGroup];
    int who[kGroup];
    for (;;) {
      int stepping = 0;
      for (int j = 0; j < n; ++j) {
        if (!active[j]) continue;
        Avatar::Impl& m = avatars[g0 + j]->impl();
        if (!m.frame_due(run[j], restarted[j], held[j])) {
          active[j] = false;
          continue;
        }
        RetargeterBatch::Step& s = steps[stepping];
        s.retargeter = &m.retargeter;
        s.user = m.prepare_frame(m.next_index);
        s.user_target_world = user_target[j];
        s.avatar_target_world = avatar_target[j];
        who[stepping++] = j;
      }
      if (stepping == 0) break;
      RetargeterBatch::step_together(steps, stepping);
      for (int i = 0; i < stepping; ++i) {
        const int j = who[i];
        Avatar::Impl& m = avatars[g0 + j]->impl();
        note_status(statuses[g0 + j], m.finish_frame(m.next_index, held[j], steps[i].user, steps[i].status));
        ++m.next_index;
        ++run[j];
      }
    }
  }
}

AvatarStatus Avatar::pose_at(double t, AvatarPose& out) const noexcept {
  const Impl& m = *impl_;
  if (m.frame_count == 0) return AvatarStatus::no_pose_yet;
  if (!std::isfinite(t)) return AvatarStatus::rejected_non_finite;
  const Convention c = m.settings.convention;
  // a: the frame at or before t (or the oldest), b: the one after it, u in [0, 1).
  int older = 0;
  while (older + 1 < m.frame_count && m.frame(older).time_s > t) ++older;
  const NetworkFrame& a = m.frame(older);
  const NetworkFrame* b = older > 0 ? &m.frame(older - 1) : nullptr;
  float u = 0.0f;
  if (b && t > a.time_s) u = static_cast<float>((t - a.time_s) / (b->time_s - a.time_s));
  const bool exact = !b || u <= 0.0f;

  const AvatarEffectors& ea = a.effectors;
  Pose head, wrist;
  Eigen::Vector3f fingertip;
  const int n = m.skeleton.joint_count;
  out.joint_count = n;
  out.time_s = t;
  if (exact) {
    head.position = ea.head_position_world;
    head.rotation = ea.head_rotation_world;
    wrist.position = ea.hand_position_world;
    wrist.rotation = ea.hand_rotation_world;
    fingertip = ea.fingertip_position_world;
    for (int j = 0; j < n; ++j) {
      const std::size_t k = static_cast<std::size_t>(j);
      out.joint_local_rotation[k] = a.pose.local_rotation[k];
      out.joint_world_rotation[k] = a.pose.rotation_world[k];
      out.joint_world_position[k] = a.pose.position_world[k];
    }
    out.action = ea.action;
    out.network_frame = a.index;
  } else {
    const AvatarEffectors& eb = b->effectors;
    head = interpolate(Pose{ea.head_position_world, ea.head_rotation_world},
                       Pose{eb.head_position_world, eb.head_rotation_world}, u);
    wrist = interpolate(Pose{ea.hand_position_world, ea.hand_rotation_world},
                        Pose{eb.hand_position_world, eb.hand_rotation_world}, u);
    fingertip = ea.fingertip_position_world + u * (eb.fingertip_position_world - ea.fingertip_position_world);
    for (int j = 0; j < n; ++j) {
      const std::size_t k = static_cast<std::size_t>(j);
      out.joint_local_rotation[k] = a.pose.local_rotation[k].slerp(u, b->pose.local_rotation[k]).normalized();
    }
    ik::forward_kinematics(m.skeleton, m.config.avatar_root_world.orientation_world(),
                           m.config.avatar_root_world.origin_world, out.joint_local_rotation.data(),
                           out.joint_world_rotation.data(), out.joint_world_position.data());
    out.action = u < 0.5f ? ea.action : eb.action;
    out.network_frame = b->index;
  }
  out.head_world = pose_from_model(head, c);
  out.wrist_world = pose_from_model(wrist, c);
  out.fingertip_world = point_from_model(fingertip, c);
  if (c != Convention::model) {
    for (int j = 0; j < n; ++j) {
      const std::size_t k = static_cast<std::size_t>(j);
      out.joint_local_rotation[k] = rotation_from_model(out.joint_local_rotation[k], c);
      out.joint_world_rotation[k] = rotation_from_model(out.joint_world_rotation[k], c);
      out.joint_world_position[k] = point_from_model(out.joint_world_position[k], c);
    }
  }
  return AvatarStatus::ok;
}

void Avatar::reset() noexcept { impl_->reset_history(); }
std::uint64_t Avatar::network_frames() const noexcept { return impl_->grid_started ? impl_->next_index : 0; }
double Avatar::latest_network_time() const noexcept {
  return impl_->frame_count > 0 ? impl_->frame(0).time_s : 0.0;
}
int Avatar::joint_count() const noexcept { return impl_->skeleton.joint_count; }
const char* Avatar::joint_name(int j) const noexcept {
  if (j < 0 || j >= impl_->skeleton.joint_count) return nullptr;
  return impl_->skeleton.names[static_cast<std::size_t>(j)].c_str();
}
const AvatarSettings& Avatar::settings() const noexcept { return impl_->settings; }
const ik::Skeleton& Avatar::skeleton() const noexcept { return impl_->skeleton; }
const NetworkFrame& Avatar::latest_frame() const noexcept {
  static const NetworkFrame none{};
  return impl_->frame_count > 0 ? impl_->frame(0) : none;
}

std::shared_ptr<const ModelWeights> default_model() {
  static const std::shared_ptr<const ModelWeights> model = [] {
    weights::LoadResult r = weights::load_default_model();
    return r.model;
  }();
  return model;
}

Result<std::shared_ptr<const ModelWeights>> load_model_file(const std::string& path) {
  Result<std::shared_ptr<const ModelWeights>> r;
  weights::LoadResult loaded = weights::load_weights_file(path);
  if (loaded) {
    r.value = loaded.model;
  } else {
    r.status = Status::error(loaded.error);
  }
  return r;
}

Result<std::shared_ptr<const ModelWeights>> load_model_memory(const void* data, std::size_t size,
                                                              const std::string& source_name) {
  Result<std::shared_ptr<const ModelWeights>> r;
  if (!data) {
    r.status = Status::error(source_name + ": no data");
    return r;
  }
  const auto* bytes = static_cast<const unsigned char*>(data);
  weights::LoadResult loaded;
  if (weights::has_binary_magic(bytes, size)) {
    loaded = weights::parse_binary_weights(bytes, size, source_name);
  } else {
    loaded = weights::parse_json_weights(std::string(reinterpret_cast<const char*>(bytes), size), source_name);
  }
  if (loaded) {
    r.value = loaded.model;
  } else {
    r.status = Status::error(loaded.error);
  }
  return r;
}

}  // namespace deixis
