#pragma once
// Which object the user points at or touches, inferred from their motion
// every frame (issue 10; the paper assumes it given, section 7).
//
// Evidence per candidate object, from three cues (paper section 3: a
// pointing completes when the eye-fingertip ray, EFRC, meets the target; a
// touch when the fingertip meets it):
//  - the EFRC ray from the dominant eye through the fingertip, extrapolated
//    `lookahead_s` along the fingertip's velocity while the hand is moving
//    (the reach is under way; its end is where the ray will be);
//  - the head turn: the head leads the hand and turns part of the way to the
//    target (about 70 % of its azimuth and 60 % of its elevation), so the
//    head's direction, extrapolated along its turn rate, predicts it before
//    the hand moves far;
//  - the arm's elevation, which says whether the ray means anything (a hand
//    hanging at the side points at the floor).
// Each cue is a squared angle over its spread; their sum (optionally
// low-pass filtered, off by default) is turned into probabilities (softmax). The target changes only
// when a candidate leads with probability >= switch_probability, by at least
// switch_margin, for dwell_s; once a hold has lasted settle_s, only with
// hold_switch_probability for hold_dwell_s. This dwell and hysteresis keep
// the target from flickering between neighbouring objects. The defaults
// were tuned on generated sessions (scene/README.md, "Proof").
//
// Idle (the hand down and still) and retraction (the hand going back down)
// keep the last target and never switch. Why: the network is trained on
// takes whose target is fixed through the idle frames before and after each
// motion; a target that followed stray glances would make the avatar's idle
// pose drift and count as false switches; and the head turn and hand lift
// that start the next deictic motion are picked up within a few frames (the
// lead time in scene/README.md). Before the first target there is a neutral
// one, 1.5 m straight ahead of each person's root at eye height.
//
// configure() and set_rooms() copy what they need into fixed storage;
// update() allocates nothing, locks nothing, throws nothing.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../features/handedness.hpp"
#include "../features/pose.hpp"
#include "../features/root_frame.hpp"
#include "../features/scale.hpp"
#include "../io/status.hpp"
#include "correspondence.hpp"
#include "room.hpp"

namespace deixis::scene {

enum class Eye { right, left, center };

inline constexpr const char* eye_name(Eye e) noexcept {
  return e == Eye::right ? "right" : (e == Eye::left ? "left" : "center");
}

/// Settings; angles in degrees, times in seconds, lengths in metres.
struct InferenceSettings {
  Eye dominant_eye = Eye::right;  ///< the EFRC starts at this eye
  float eye_separation_m = 0.063f;  ///< interpupillary distance
  /// The eyes' midpoint in the tracked head's frame (x right, y up, z
  /// forward). Zero for deixis sessions, whose head point is that midpoint
  /// (features/root_frame.hpp); a tracker at the back of the head sets it.
  Eigen::Vector3f eyes_center_head = Eigen::Vector3f::Zero();
  Hand hand = Hand::right;  ///< the pointing hand (the shoulder the arm elevation is measured from)
  float user_scale = 1.0f;  ///< height / 1.70 m: sizes the shoulder offset and the touch reach

  float ray_sigma_deg = 3.0f;        ///< spread of the EFRC cue with the hand still
  float ray_sigma_per_speed = 6.0f;  ///< plus this many degrees per m/s of fingertip speed (a moving ray is a guess)
  float heading_sigma_deg = 8.0f;    ///< spread of the reach-heading cue (the hand's path bends; 12 measured worse on the tuning sessions, 6 mixed)
  float heading_floor_m = 0.02f;     ///< the heading cue's spread near the end point
  float reach_near_m = 0.3f;         ///< pointing: the fingertip ends this far from the eye at least
  float reach_far_m = 0.9f;          ///< and at most (times user_scale)
  float touch_depth_sigma_m = 0.06f; ///< touchable objects: the fingertip's distance short of them, still hand
  float head_sigma_deg = 4.0f;       ///< spread of the head-turn cue (plus head_share_spread of the angle)
  float head_share_yaw = 0.7f;       ///< the head turns this share of the target's azimuth
  float head_share_pitch = 0.6f;     ///< and of its elevation
  float head_share_spread = 0.25f;   ///< how much that share varies between people
  float lookahead_s = 0.15f;         ///< fingertip extrapolation while reaching
  float head_lookahead_s = 0.15f;    ///< head-turn extrapolation
  /// Decelerating, the fingertip is extrapolated no further than where a
  /// constant deceleration would stop it (v^2 / 2a, i.e. v / 2a seconds of
  /// v): a fixed lookahead overshoots a minimum-jerk reach's end 2 to 5 times
  /// over its last quarter, which favoured the neighbour beyond the target
  /// (e.g. the upper of two touchables 6 cm apart for a hand rising to the
  /// lower). Tuned: touch PE difference 0.24 -> 0.12 cm on seed 4, the rest
  /// unchanged or better (scene/README.md, "Proof").
  bool lookahead_stops = true;
  /// Low-pass of each object's evidence; 0 (none) by default: the dwell and
  /// hysteresis below keep the target from flickering, and a 0.05 s filter
  /// only delayed the evidence by 1 to 2 frames, which on the tuning
  /// sessions cost the avatar more (wrong neighbours held longer: HE / VE /
  /// PE differences +0.21 / +0.22 / +0.39 with it, +0.08 / +0.16 / +0.29
  /// without).
  float evidence_time_constant_s = 0.0f;
  /// Low-pass of the fingertip velocity (and acceleration) and the head's
  /// turn rate. 0.03 s (from 0.05) picks the reach's heading up a frame
  /// sooner; tuned on sessions with about 1 mm of tracker noise plus tremor,
  /// a noisier tracker may want more.
  float velocity_time_constant_s = 0.03f;

  /// Reaching: the leader needs this. Lower is earlier: a target held from
  /// the reach's start costs the avatar less than a later one, and a wrong
  /// early pick is corrected by the next frames (a more conservative rule,
  /// 0.5 to 0.7 or a longer dwell, measured worse on every figure).
  float switch_probability = 0.3f;
  float switch_margin = 0.1f;             ///< over the current target's probability
  float dwell_s = 0.033f;                 ///< for this long (one frame at 30 fps; two measured worse)
  float hold_switch_probability = 0.8f;   ///< holding still: stronger evidence
  float hold_dwell_s = 0.15f;             ///< for longer
  float settle_s = 0.3f;                  ///< the first this long of a hold counts as the reach's end (its ray is the best yet)

  float idle_elevation_deg = 25.0f;       ///< arm below this off straight down, and not rising: idle
  float still_speed_mps = 0.08f;          ///< fingertip slower than this: holding (or idle)
  float retract_rate_deg_s = 45.0f;       ///< arm lowering faster than this: retracting
  float contact_distance_m = 0.01f;       ///< fingertip this close to a touchable box: contact

  /// An empty string when every value is usable, else the reason.
  const char* invalid_reason() const noexcept {
    const auto pos = [](float v) { return std::isfinite(v) && v > 0.0f; };
    const auto nonneg = [](float v) { return std::isfinite(v) && v >= 0.0f; };
    if (!(nonneg(eye_separation_m) && eye_separation_m <= 0.1f)) return "eye_separation_m must be 0..0.1";
    if (!eyes_center_head.allFinite() || eyes_center_head.norm() > 0.3f) return "eyes_center_head must be within 0.3 m";
    if (!(user_scale >= 0.2f && user_scale <= 2.0f)) return "user_scale must be 0.2..2";
    if (!pos(ray_sigma_deg) || !pos(head_sigma_deg)) return "ray_sigma_deg and head_sigma_deg must be > 0";
    if (!(nonneg(head_share_yaw) && head_share_yaw <= 1.5f && nonneg(head_share_pitch) && head_share_pitch <= 1.5f &&
          nonneg(head_share_spread) && head_share_spread <= 1.5f))
      return "head_share_* must be 0..1.5";
    if (!(nonneg(lookahead_s) && lookahead_s <= 1.0f && nonneg(head_lookahead_s) && head_lookahead_s <= 1.0f))
      return "lookahead times must be 0..1 s";
    if (!(nonneg(evidence_time_constant_s) && evidence_time_constant_s <= 2.0f && nonneg(velocity_time_constant_s) &&
          velocity_time_constant_s <= 2.0f))
      return "time constants must be 0..2 s";
    if (!(switch_probability > 0.0f && switch_probability <= 1.0f && hold_switch_probability > 0.0f &&
          hold_switch_probability <= 1.0f && nonneg(switch_margin) && switch_margin < 1.0f))
      return "switch probabilities must be in (0, 1] and the margin in [0, 1)";
    if (!(nonneg(dwell_s) && dwell_s <= 5.0f && nonneg(hold_dwell_s) && hold_dwell_s <= 5.0f && nonneg(settle_s) &&
          settle_s <= 5.0f))
      return "dwell times must be 0..5 s";
    if (!(nonneg(idle_elevation_deg) && idle_elevation_deg < 90.0f)) return "idle_elevation_deg must be 0..90";
    if (!pos(still_speed_mps) || !pos(retract_rate_deg_s) || !pos(contact_distance_m))
      return "still_speed_mps, retract_rate_deg_s and contact_distance_m must be > 0";
    return "";
  }
};

/// What the user is doing, from the hand's motion.
enum class MotionPhase { idle, reaching, holding, retracting };

inline constexpr const char* phase_name(MotionPhase p) noexcept {
  switch (p) {
    case MotionPhase::idle: return "idle";
    case MotionPhase::reaching: return "reaching";
    case MotionPhase::holding: return "holding";
    case MotionPhase::retracting: return "retracting";
  }
  return "?";
}

/// One frame's result. Positions in each person's room (model convention,
/// metres). `user_target_world` and `avatar_target_world` are what
/// Retargeter::step takes (it glides them through its TargetTransition).
/// The id pointers are owned by the TargetInference and stay valid until
/// its next set_rooms().
struct InferredTarget {
  bool has_target = false;   ///< false until a first object is chosen (targets are then the neutral ones)
  int user_object = -1;      ///< index into the user room's objects, -1 for none
  int avatar_object = -1;    ///< index into the avatar room's objects, -1 for none
  const char* user_object_id = "";
  const char* avatar_object_id = "";
  MatchKind match = MatchKind::none;
  DeicticAction action = DeicticAction::pointing;
  float confidence = 0.0f;   ///< the chosen object's probability this frame, 0..1
  MotionPhase phase = MotionPhase::idle;
  bool switched = false;     ///< the target changed on this frame
  Eigen::Vector3f user_target_world = Eigen::Vector3f::Zero();
  Eigen::Vector3f avatar_target_world = Eigen::Vector3f::Zero();
  /// Where on the object: the EFRC ray's entry into its box (pointing), the
  /// contact point (touching, once in contact), else the object's position.
  Eigen::Vector3f point_on_object_world = Eigen::Vector3f::Zero();
};

class TargetInference {
 public:
  TargetInference() = default;

  /// Settings and both rooms; the state restarts. Refuses invalid settings.
  Status configure(const InferenceSettings& settings, const Room& user_room, const Room& avatar_room) {
    const char* why = settings.invalid_reason();
    if (why[0] != '\0') return Status::error(std::string("inference settings: ") + why);
    if (user_room.objects.size() > static_cast<std::size_t>(kMaxObjects) ||
        avatar_room.objects.size() > static_cast<std::size_t>(kMaxObjects))
      return Status::error("inference: a room holds more than " + std::to_string(kMaxObjects) + " objects");
    settings_ = settings;
    configured_ = true;
    set_rooms(user_room, avatar_room);
    reset();
    return Status::ok();
  }

  /// A room changed (object added, moved or removed): take both again. The
  /// current target is kept by id; if it was removed, its last point is held
  /// (user_object -1) until the next target is chosen. No allocation.
  void set_rooms(const Room& user_room, const Room& avatar_room) noexcept {
    char current_id[kMaxIdLength + 1];
    std::strncpy(current_id, current_ >= 0 ? user_[static_cast<std::size_t>(current_)].id : "", sizeof current_id);
    current_id[kMaxIdLength] = '\0';
    correspondence_.build(user_room, avatar_room);
    user_root_ = user_room.placement_world;
    avatar_root_ = avatar_room.placement_world;
    n_user_ = std::min<int>(static_cast<int>(user_room.objects.size()), kMaxObjects);
    n_avatar_ = std::min<int>(static_cast<int>(avatar_room.objects.size()), kMaxObjects);
    for (int i = 0; i < n_user_; ++i) copy_object(user_room.objects[static_cast<std::size_t>(i)], user_[static_cast<std::size_t>(i)]);
    for (int i = 0; i < n_avatar_; ++i)
      copy_object(avatar_room.objects[static_cast<std::size_t>(i)], avatar_[static_cast<std::size_t>(i)]);
    const int kept = current_id[0] != '\0' ? find_user(current_id) : -1;
    if (current_ >= 0 && kept < 0) {
      current_ = -1;  // removed: hold its last point
      output_.user_object = output_.avatar_object = -1;
      output_.user_object_id = output_.avatar_object_id = "";
      output_.match = MatchKind::none;
    } else {
      current_ = kept;
    }
    for (int i = 0; i < n_user_; ++i) evidence_[static_cast<std::size_t>(i)] = 0.0f;
    evidence_started_ = false;
    leader_ = -1;
    dwell_ = 0.0f;
  }

  /// Forget the motion history and the target (neutral targets again).
  void reset() noexcept {
    started_ = false;
    current_ = -1;
    leader_ = -1;
    dwell_ = 0.0f;
    evidence_started_ = false;
    in_contact_ = false;
    output_ = InferredTarget{};
    output_.user_target_world = user_root_.point_to_world(Eigen::Vector3f(0.0f, 0.0f, 1.5f));
    output_.avatar_target_world = avatar_root_.point_to_world(Eigen::Vector3f(0.0f, 0.0f, 1.5f));
    output_.point_on_object_world = output_.user_target_world;
  }

  bool configured() const noexcept { return configured_; }
  const InferenceSettings& settings() const noexcept { return settings_; }
  const Correspondence& correspondence() const noexcept { return correspondence_; }
  /// This frame's probability of user object i (0 for objects that cannot be targeted).
  float probability(int user_object) const noexcept {
    return user_object >= 0 && user_object < n_user_ ? probability_[static_cast<std::size_t>(user_object)] : 0.0f;
  }

  /// One frame: time in seconds (increasing), the tracked head pose and the
  /// pointing hand's index fingertip in the user's room. A non-finite input,
  /// or time not increasing, leaves the state as it was and returns the last
  /// result (switched false).
  const InferredTarget& update(double time_s, const Pose& head_world, const Eigen::Vector3f& fingertip_world) noexcept {
    output_.switched = false;
    if (!configured_ || !std::isfinite(time_s) || !head_world.all_finite() || !fingertip_world.allFinite() ||
        (started_ && !(time_s > last_time_)))
      return output_;
    const InferenceSettings& s = settings_;
    const Eigen::Quaternionf head_q = head_world.rotation.normalized();
    const float side = s.dominant_eye == Eye::right ? 0.5f : (s.dominant_eye == Eye::left ? -0.5f : 0.0f);
    const Eigen::Vector3f eye =
        head_world.position + head_q * (s.eyes_center_head + Eigen::Vector3f(side * s.eye_separation_m, 0.0f, 0.0f));
    const Eigen::Vector3f head_forward_root = user_root_.rotation_to_root(head_q.toRotationMatrix()).col(2);
    const float head_yaw = std::atan2(head_forward_root.x(), head_forward_root.z());
    const float head_pitch = std::atan2(head_forward_root.y(), std::hypot(head_forward_root.x(), head_forward_root.z()));
    const float hand_sign = s.hand == Hand::right ? 1.0f : -1.0f;
    const Eigen::Vector3f shoulder =
        user_root_.point_to_world(s.user_scale * Eigen::Vector3f(0.19f * hand_sign, -0.22f, -0.06f));
    const Eigen::Vector3f arm = fingertip_world - shoulder;
    const float elevation = std::acos(std::clamp(-arm.y() / std::max(arm.norm(), 1e-6f), -1.0f, 1.0f));

    const bool first = !started_;
    const float dt_frame = first ? 0.0f : static_cast<float>(time_s - last_time_);
    if (first) {
      started_ = true;
      velocity_.setZero();
      acceleration_.setZero();
      elevation_rate_ = 0.0f;
      head_rate_.setZero();
    } else {
      const float dt = dt_frame;
      if (dt > 0.5f) {  // a gap: rates from before it mean nothing
        velocity_.setZero();
        acceleration_.setZero();
        elevation_rate_ = 0.0f;
        head_rate_.setZero();
      } else {
        const float a = dt / (s.velocity_time_constant_s + dt);
        const Eigen::Vector3f last_velocity = velocity_;
        velocity_ += a * ((fingertip_world - last_tip_) / dt - velocity_);
        acceleration_ += a * ((velocity_ - last_velocity) / dt - acceleration_);
        elevation_rate_ += a * ((elevation - last_elevation_) / dt - elevation_rate_);
        const Eigen::Vector2f head_now(head_yaw, head_pitch);
        head_rate_ += a * ((head_now - last_head_) / dt - head_rate_);
      }
    }
    last_time_ = time_s;
    last_tip_ = fingertip_world;
    last_elevation_ = elevation;
    last_head_ = Eigen::Vector2f(head_yaw, head_pitch);

    // Phase of the motion.
    const float deg = 3.14159265f / 180.0f;
    const float speed = velocity_.norm();
    MotionPhase phase;
    if (elevation_rate_ < -s.retract_rate_deg_s * deg && speed > s.still_speed_mps)
      phase = MotionPhase::retracting;
    else if (speed <= s.still_speed_mps)
      phase = elevation < s.idle_elevation_deg * deg ? MotionPhase::idle : MotionPhase::holding;
    else if (elevation < s.idle_elevation_deg * deg && elevation_rate_ <= 0.0f)
      phase = MotionPhase::idle;
    else
      phase = MotionPhase::reaching;
    if (phase == MotionPhase::holding && output_.phase != MotionPhase::holding) hold_start_ = time_s;
    output_.phase = phase;

    // Evidence per candidate.
    // Decelerating, a reach stops about v^2 / 2a further on.
    const float a_along = speed > 1e-4f ? acceleration_.dot(velocity_) / speed : 0.0f;
    const float stop_s = s.lookahead_stops && a_along < 0.0f ? speed / (-2.0f * a_along) : 1e30f;
    const Eigen::Vector3f tip_ahead =
        phase == MotionPhase::reaching ? Eigen::Vector3f(fingertip_world + std::min(s.lookahead_s, stop_s) * velocity_) : fingertip_world;
    const Eigen::Vector3f ray = (tip_ahead - eye).normalized();
    const Eigen::Vector2f head_ahead = last_head_ + s.head_lookahead_s * head_rate_;
    // The EFRC means little while the arm hangs: its weight grows with elevation.
    const float ray_weight = std::clamp((elevation - 20.0f * deg) / (30.0f * deg), 0.0f, 1.0f);
    const float alpha = dt_frame > 0.0f && dt_frame <= 0.5f ? dt_frame / (s.evidence_time_constant_s + dt_frame) : 1.0f;
    // A ray swept by a moving hand says less: its spread grows with speed.
    const float ray_sigma = (s.ray_sigma_deg + s.ray_sigma_per_speed * speed) * deg, head_sigma = s.head_sigma_deg * deg;
    const float depth_sigma = s.touch_depth_sigma_m * (1.0f + 5.0f * speed);
    const float tip_distance = (tip_ahead - eye).norm();
    // The reach's heading: a minimum-jerk reach starts and ends along the
    // line to its end point, so the velocity points at where the fingertip
    // will stop (on the eye-object ray for a pointing, on the object for a touch).
    const bool heading_valid = phase == MotionPhase::reaching && speed > s.still_speed_mps;
    const Eigen::Vector3f heading = heading_valid ? Eigen::Vector3f(velocity_ / speed) : Eigen::Vector3f::Zero();
    // Velocity noise (about 1 cm/s after smoothing) blurs a slow heading.
    const float heading_sigma = s.heading_sigma_deg * deg + 0.01f / std::max(speed, 1e-3f);
    const Eigen::Matrix3f world_to_root = user_root_.rotation_world().transpose();
    float best_energy = 1e30f;
    int leader = -1;
    for (int i = 0; i < n_user_; ++i) {
      Candidate& c = user_[static_cast<std::size_t>(i)];
      float& e = evidence_[static_cast<std::size_t>(i)];
      if (!c.pointable && !c.touchable) {
        e = 1e30f;
        continue;
      }
      const Eigen::Vector3f to_object = c.position_world - eye;
      const float distance = std::max(to_object.norm(), 1e-3f);
      // Angle off the ray, less part of the object's angular size (a big
      // object is met off-centre).
      const bool touch_only = c.touchable && !c.pointable;
      const float off_ray = std::acos(std::clamp(ray.dot(to_object) / distance, -1.0f, 1.0f));
      const float radius = std::atan(0.5f * c.mean_half_extent / distance);
      const float ray_term = std::max(0.0f, off_ray - radius) / ray_sigma;
      // A touch ends with the fingertip on the object, not short of it.
      const float depth_term =
          touch_only ? std::max(0.0f, distance - c.mean_half_extent - tip_distance) / depth_sigma : 0.0f;
      // The head-turn cue, in the root frame: the head turns a share of the way.
      const Eigen::Vector3f o_root = world_to_root * (c.position_world - head_world.position);
      const float o_yaw = std::atan2(o_root.x(), o_root.z());
      const float o_pitch = std::atan2(o_root.y(), std::hypot(o_root.x(), o_root.z()));
      const float yaw_term = (head_ahead.x() - s.head_share_yaw * o_yaw) / (head_sigma + s.head_share_spread * std::abs(o_yaw));
      const float pitch_term =
          (head_ahead.y() - s.head_share_pitch * o_pitch) / (head_sigma + s.head_share_spread * std::abs(o_pitch));
      float heading_term = 0.0f;
      if (heading_valid) {
        Eigen::Vector3f end = c.position_world;
        if (!(c.touchable && !c.pointable)) {
          // The end of a pointing: on the eye-object ray, the arm's reach from the eye,
          // taken nearest to the hand's line of travel.
          const Eigen::Vector3f d = to_object / distance;
          const Eigen::Vector3f w = eye - fingertip_world;
          const float b = d.dot(heading), dd = d.dot(w), e2 = heading.dot(w);
          const float den = 1.0f - b * b;
          float along = den > 1e-6f ? (b * e2 - dd) / den : -dd;
          along = std::clamp(along, s.reach_near_m * s.user_scale, std::min(s.reach_far_m * s.user_scale, distance));
          end = eye + along * d;
        }
        // How far the end point lies off the hand's line of travel (or behind
        // it), over a spread that widens with the way still to go.
        const Eigen::Vector3f to_end = end - fingertip_world;
        const float ahead = to_end.dot(heading);
        const float off_line = (to_end - ahead * heading).norm() + std::max(0.0f, -ahead);
        heading_term = off_line / (s.heading_floor_m + std::tan(heading_sigma) * to_end.norm());
      }
      const float energy = ray_weight * (ray_term * ray_term + depth_term * depth_term) + yaw_term * yaw_term +
                           pitch_term * pitch_term + heading_term * heading_term;
      e = evidence_started_ ? e + alpha * (energy - e) : energy;
      if (e < best_energy) {
        best_energy = e;
        leader = i;
      }
    }
    evidence_started_ = true;
    float total = 0.0f;
    for (int i = 0; i < n_user_; ++i) {
      const float e = evidence_[static_cast<std::size_t>(i)];
      const float p = e >= 1e29f ? 0.0f : std::exp(-0.5f * (e - best_energy));
      probability_[static_cast<std::size_t>(i)] = p;
      total += p;
    }
    for (int i = 0; i < n_user_; ++i) probability_[static_cast<std::size_t>(i)] = total > 0.0f ? probability_[static_cast<std::size_t>(i)] / total : 0.0f;

    // Dwell and hysteresis.
    const bool may_switch = phase == MotionPhase::reaching || phase == MotionPhase::holding;
    if (!may_switch || leader < 0 || leader == current_) {
      leader_ = -1;
      dwell_ = 0.0f;
    } else {
      const bool holding = phase == MotionPhase::holding && time_s - hold_start_ > s.settle_s;
      const float p_lead = probability_[static_cast<std::size_t>(leader)];
      const float p_cur = current_ >= 0 ? probability_[static_cast<std::size_t>(current_)] : 0.0f;
      const bool strong = p_lead >= (holding ? s.hold_switch_probability : s.switch_probability) &&
                          p_lead - p_cur >= s.switch_margin;
      if (!strong) {
        leader_ = -1;
        dwell_ = 0.0f;
      } else {
        if (leader != leader_) {
          leader_ = leader;
          dwell_ = 0.0f;
        } else {
          dwell_ += dt_frame;
        }
        if (dwell_ + 1e-4f >= (holding ? s.hold_dwell_s : s.dwell_s)) {
          current_ = leader;
          leader_ = -1;
          dwell_ = 0.0f;
          in_contact_ = false;
          output_.switched = true;
        }
      }
    }

    if (current_ >= 0) fill_target(eye, ray, fingertip_world);
    output_.has_target = output_.has_target || current_ >= 0;
    output_.confidence = current_ >= 0 ? probability_[static_cast<std::size_t>(current_)] : 0.0f;
    return output_;
  }

  const InferredTarget& last() const noexcept { return output_; }

 private:
  struct Candidate {
    char id[kMaxIdLength + 1] = {};
    Eigen::Vector3f position_world = Eigen::Vector3f::Zero();
    OrientedBox box;
    float mean_half_extent = 0.0f;
    bool pointable = false, touchable = false;
  };

  static void copy_object(const SceneObject& o, Candidate& c) noexcept {
    std::strncpy(c.id, o.id.c_str(), kMaxIdLength);
    c.id[kMaxIdLength] = '\0';
    c.position_world = o.position_world;
    c.box = o.box_world;
    c.mean_half_extent = o.box_world.half_extents.mean();
    c.pointable = o.pointable;
    c.touchable = o.touchable;
  }

  int find_user(const char* id) const noexcept {
    for (int i = 0; i < n_user_; ++i)
      if (std::strcmp(user_[static_cast<std::size_t>(i)].id, id) == 0) return i;
    return -1;
  }

  /// The chosen object's action, targets and point, into output_.
  void fill_target(const Eigen::Vector3f& eye, const Eigen::Vector3f& ray, const Eigen::Vector3f& tip) noexcept {
    const Candidate& c = user_[static_cast<std::size_t>(current_)];
    const ObjectMatch m = correspondence_.match(current_);
    const Candidate* a = m.avatar_object >= 0 ? &avatar_[static_cast<std::size_t>(m.avatar_object)] : nullptr;
    // Touching: a touchable object that cannot be pointed at, or one within
    // the Retargeter's automatic reach (features/scale.hpp), so both agree.
    const float reach = (c.position_world - user_root_.origin_world).norm();
    const bool touching = c.touchable && (!c.pointable || action_for_target_distance(reach, settings_.user_scale) ==
                                                              DeicticAction::touching);
    output_.user_object = current_;
    output_.user_object_id = c.id;
    output_.avatar_object = m.avatar_object;
    output_.avatar_object_id = a ? a->id : "";
    output_.match = m.kind;
    output_.action = touching ? DeicticAction::touching : DeicticAction::pointing;
    Eigen::Vector3f user_point = c.position_world;
    if (touching) {
      // In contact, the touch point follows the fingertip over the box.
      in_contact_ = distance_to_box(c.box, tip) <= settings_.contact_distance_m;
      if (in_contact_) contact_point_ = closest_point_on_box(c.box, tip);
      if (in_contact_) user_point = contact_point_;
      output_.point_on_object_world = user_point;
    } else {
      const float t = ray_box_entry(c.box, eye, ray);
      output_.point_on_object_world = t >= 0.0f ? Eigen::Vector3f(eye + t * ray) : c.position_world;
    }
    output_.user_target_world = user_point;
    if (!a)
      output_.avatar_target_world = same_place_for_avatar(user_root_, avatar_root_, user_point);
    else if (touching)
      output_.avatar_target_world = from_box_normalized(a->box, to_box_normalized(c.box, user_point));
    else
      output_.avatar_target_world = a->position_world;
  }

  InferenceSettings settings_;
  bool configured_ = false;
  Correspondence correspondence_;
  RootFrame user_root_, avatar_root_;
  int n_user_ = 0, n_avatar_ = 0;
  std::array<Candidate, kMaxObjects> user_{}, avatar_{};
  std::array<float, kMaxObjects> evidence_{}, probability_{};
  bool evidence_started_ = false;

  bool started_ = false;
  double last_time_ = 0.0;
  Eigen::Vector3f last_tip_ = Eigen::Vector3f::Zero(), velocity_ = Eigen::Vector3f::Zero(),
                  acceleration_ = Eigen::Vector3f::Zero();
  float last_elevation_ = 0.0f, elevation_rate_ = 0.0f;
  Eigen::Vector2f last_head_ = Eigen::Vector2f::Zero(), head_rate_ = Eigen::Vector2f::Zero();

  double hold_start_ = 0.0;
  int current_ = -1, leader_ = -1;
  float dwell_ = 0.0f;
  bool in_contact_ = false;
  Eigen::Vector3f contact_point_ = Eigen::Vector3f::Zero();
  InferredTarget output_;
};

}  // namespace deixis::scene
