#pragma once
// Synthetic deictic sessions for tests and benchmarks: a person standing at
// their root points at (or touches) a sequence of targets with minimum-jerk
// reaches, the head leading and turning part of the way. Every completion
// state meets its definition exactly (pointing: the fingertip on the
// eye-target line; touching: the fingertip on the target), so a test can
// measure the avatar against the ideal. Model convention, metres, 30 fps.
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/retargeter.hpp"
#include "features/root_frame.hpp"
#include "features/scale.hpp"

namespace deixis::testing {

struct SyntheticFrame {
  double time = 0.0;
  TrackingSample_world user;
  Eigen::Vector3f user_target_world = Eigen::Vector3f::Zero();
  Eigen::Vector3f avatar_target_world = Eigen::Vector3f::Zero();
  bool completion_state = false;  ///< middle of a hold: the pose meets its definition
};

/// One deictic act: a target for the user and the corresponding one for the
/// avatar, both in root-frame coordinates of their person.
struct DeicticAct {
  Eigen::Vector3f user_target_root;
  Eigen::Vector3f avatar_target_root;
  bool touching = false;
};

inline double minimum_jerk(double u) {
  u = u < 0 ? 0 : (u > 1 ? 1 : u);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

/// Head rotation looking along `dir` (root frame), yaw then pitch, no roll.
inline Eigen::Matrix3f look_rotation(const Eigen::Vector3f& dir) {
  const Eigen::Vector3f f = dir.normalized();
  const Eigen::Vector3f r = Eigen::Vector3f::UnitY().cross(f).normalized();
  Eigen::Matrix3f m;
  m.col(0) = r;
  m.col(1) = f.cross(r);
  m.col(2) = f;
  return m;
}

/// A target on the paper's cylindrical grid (section 3.1): azimuth from the
/// root's forward axis (positive to the right, +x), height relative to eye
/// level, horizontal distance.
inline Eigen::Vector3f cylinder_target(double azimuth_deg, double height, double distance) {
  const double a = azimuth_deg * 3.14159265358979323846 / 180.0;
  return Eigen::Vector3f(float(distance * std::sin(a)), float(height), float(distance * std::cos(a)));
}

/// Builds the session. `user_root` and `avatar_root` place the two people in
/// their rooms; `user_scale` sizes the user's body.
inline std::vector<SyntheticFrame> synthetic_session(const std::vector<DeicticAct>& acts, const RootFrame& user_root,
                                                     const RootFrame& avatar_root, float user_scale) {
  const double fps = 30.0;
  const double idle = 0.5, head_lead = 0.2, reach = 0.8, hold = 1.0, back = 0.8;
  const float s = user_scale;
  const Eigen::Vector3f rest_tip(0.22f * s, -0.78f * s, 0.08f * s);
  const float finger = 0.09f * s;
  std::vector<SyntheticFrame> frames;
  double t0 = 0.0;
  for (const DeicticAct& act : acts) {
    const Eigen::Vector3f to_target = act.user_target_root;  // the head sits at the root origin
    const Eigen::Vector3f cs_tip = act.touching ? act.user_target_root : Eigen::Vector3f(0.6f * s * to_target.normalized());
    // The head turns part of the way toward the target.
    const float yaw = std::atan2(to_target.x(), to_target.z());
    const float pitch = std::atan2(to_target.y(), Eigen::Vector2f(to_target.x(), to_target.z()).norm());
    const Eigen::Vector3f gaze(std::sin(0.75f * yaw) * std::cos(0.6f * pitch), std::sin(0.6f * pitch),
                               std::cos(0.75f * yaw) * std::cos(0.6f * pitch));
    const double length = idle + head_lead + reach + hold + back + idle;
    const int n = int(std::round(length * fps));
    for (int k = 0; k < n; ++k) {
      const double t = k / fps;
      const double head_u = minimum_jerk((t - idle) / reach) - minimum_jerk((t - idle - head_lead - reach - hold) / back);
      const double hand_u =
          minimum_jerk((t - idle - head_lead) / reach) - minimum_jerk((t - idle - head_lead - reach - hold) / back);
      // A curved path: the hand rises a little off the straight line mid-reach.
      const Eigen::Vector3f lift(0.0f, float(0.06 * s * std::sin(3.14159265358979 * hand_u)), 0.0f);
      const Eigen::Vector3f tip_root = rest_tip + float(hand_u) * (cs_tip - rest_tip) + lift;
      const Eigen::Vector3f head_dir =
          (Eigen::Vector3f::UnitZ() + float(head_u) * (gaze - Eigen::Vector3f::UnitZ())).normalized();
      const Eigen::Matrix3f head_r = look_rotation(head_dir);
      const Eigen::Vector3f hand_dir =
          (Eigen::Vector3f(0, -1, 0.15f) + float(hand_u) * ((cs_tip - Eigen::Vector3f::Zero()).normalized() -
                                                          Eigen::Vector3f(0, -1, 0.15f)))
              .normalized();
      const Eigen::Matrix3f hand_r = look_rotation(hand_dir);
      SyntheticFrame f;
      f.time = t0 + t;
      f.user.head_position = user_root.point_to_world(Eigen::Vector3f::Zero());
      f.user.head_rotation = Eigen::Quaternionf(user_root.rotation_to_world(head_r));
      f.user.fingertip_position = user_root.point_to_world(tip_root);
      f.user.hand_position = user_root.point_to_world(tip_root - hand_r.col(2) * finger);
      f.user.hand_rotation = Eigen::Quaternionf(user_root.rotation_to_world(hand_r));
      f.user_target_world = user_root.point_to_world(act.user_target_root);
      f.avatar_target_world = avatar_root.point_to_world(act.avatar_target_root);
      const double hold_mid = idle + head_lead + reach + 0.5 * hold;
      f.completion_state = std::abs(t - hold_mid) < 0.5 / fps;
      frames.push_back(f);
    }
    t0 += n / fps;
  }
  return frames;
}

/// The same session performed with the left hand: every pose and target
/// mirrored about its person's sagittal plane.
inline std::vector<SyntheticFrame> mirrored_session(std::vector<SyntheticFrame> frames, const RootFrame& user_root,
                                                    const RootFrame& avatar_root) {
  const auto point = [](const RootFrame& r, const Eigen::Vector3f& p) {
    Eigen::Vector3f q = r.point_to_root(p);
    q.x() = -q.x();
    return r.point_to_world(q);
  };
  const auto rotation = [](const RootFrame& r, const Eigen::Quaternionf& q) {
    Eigen::Matrix3f m = r.rotation_to_root(q.toRotationMatrix());
    m.row(0) = -m.row(0);
    m.col(0) = -m.col(0);
    return Eigen::Quaternionf(r.rotation_to_world(m));
  };
  for (SyntheticFrame& f : frames) {
    f.user.head_position = point(user_root, f.user.head_position);
    f.user.head_rotation = rotation(user_root, f.user.head_rotation);
    f.user.hand_position = point(user_root, f.user.hand_position);
    f.user.hand_rotation = rotation(user_root, f.user.hand_rotation);
    f.user.fingertip_position = point(user_root, f.user.fingertip_position);
    f.user_target_world = point(user_root, f.user_target_world);
    f.avatar_target_world = point(avatar_root, f.avatar_target_world);
  }
  return frames;
}

}  // namespace deixis::testing
