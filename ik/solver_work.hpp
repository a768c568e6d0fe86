// Scratch state and joint moves shared by the FABRIK and CCD solvers. Internal:
// everything here is in the avatar's root frame, on the caller's stack.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "effectors.hpp"
#include "pose.hpp"
#include "skeleton.hpp"
#include "solver_settings.hpp"

namespace deixis::ik::detail {

// Targets in joint terms: the rotation each effector joint should have.
struct JointTargets {
  Eigen::Vector3f head_position;
  Eigen::Quaternionf head_rotation;
  Eigen::Vector3f wrist_position;  // moved by what the finger cannot reach
  Eigen::Quaternionf wrist_rotation;
  Eigen::Vector3f tip_position;
  Eigen::Vector3f hand_position;  // the hand target as given
};

struct Work {
  const Skeleton& s;
  const SolverSettings& settings;
  Eigen::Quaternionf local[kMaxJoints];
  Eigen::Quaternionf local_start[kMaxJoints];  // at the start of the iteration: the step cap's reference
  Eigen::Quaternionf rot[kMaxJoints];           // joint rotation in the root frame
  Eigen::Vector3f pos[kMaxJoints];              // joint position in the root frame
  Eigen::Vector3f reach[kMaxJoints];            // FABRIK forward-pass positions

  float swivel_full_bend = deg_to_rad(10.0f);  // bends below this swivel in proportion
  Work(const Skeleton& skeleton, const SolverSettings& st) : s(skeleton), settings(st) {}

  void fk(int first = 0) {
    forward_kinematics(s, Eigen::Quaternionf::Identity(), Eigen::Vector3f::Zero(), local, rot, pos, first);
  }
  // FK along one chain only, from chain index `from` on (the pinned finger).
  void chain_fk(const Chain& c, int from) {
    for (int k = from; k < c.size; ++k) {
      const int j = c.joints[k], p = s.parent[j];
      rot[j] = rot[p] * local[j];
      pos[j] = pos[p] + rot[p] * s.offset_parent[j];
    }
  }
  Eigen::Quaternionf parent_rot(int j) const {
    return s.parent[j] < 0 ? Eigen::Quaternionf::Identity() : rot[s.parent[j]];
  }
  void begin_iteration() {
    for (int j = 0; j < s.joint_count; ++j) local_start[j] = local[j];
  }
  // New local rotation for j: capped against the iteration's start, then clamped
  // to the limits (last, so that limits always hold). Updates rot[j].
  void set_local(int j, const Eigen::Quaternionf& wanted) {
    const Eigen::Quaternionf capped = cap_rotation_step(local_start[j], wanted.normalized(), settings.max_step_rad);
    local[j] = clamp_to_limits(capped, s.limits[j]);
    rot[j] = parent_rot(j) * local[j];
  }
  // Rotate j by `delta` (root frame) about its own position.
  void rotate_by(int j, const Eigen::Quaternionf& delta) {
    set_local(j, parent_rot(j).conjugate() * (delta * rot[j]));
  }
  // Turn j so that its child c points at `goal`, keeping j's twist: the new local
  // rotation is the swing from the (twisted) rest bone to the goal times the old
  // twist, so that twist only changes where a solver asks for it (no drift of the
  // twist as the bone sweeps around). Updates c's position and rotation.
  void aim(int j, int c, const Eigen::Vector3f& goal, float follow = 1.0f) {
    const Eigen::Vector3f want_parent = parent_rot(j).conjugate() * (goal - pos[j]);
    if (want_parent.squaredNorm() < 1e-16f) {
      // nothing to aim at
    } else if (std::abs((s.offset_parent[c] / s.bone_length[c])[s.limits[j].twist_axis]) < 0.95f) {
      // A bone off the twist axis (the neck): the shortest turn from where it points.
      const Eigen::Quaternionf wanted = rotation_between(local[j] * s.offset_parent[c], want_parent) * local[j];
      set_local(j, follow >= 1.0f ? wanted : local[j].slerp(follow, wanted));
    } else {
      const int t = s.limits[j].twist_axis;
      const Eigen::Quaternionf twist = twist_about(local[j], Eigen::Vector3f::Unit(t));
      const Eigen::Vector3f twisted_rest = twist * s.offset_parent[c];
      const Eigen::Quaternionf wanted = rotation_between(twisted_rest, want_parent) * twist;
      set_local(j, follow >= 1.0f ? wanted : local[j].slerp(follow, wanted));
    }
    pos[c] = pos[j] + rot[j] * s.offset_parent[c];
    rot[c] = rot[j] * local[c];
  }
  // Before a hinge-like joint j aims its child at `goal`: turn j's parent about
  // its own bone (which keeps j in place) so that j's bend plane holds the goal.
  // Of the two ways round, the one that keeps the parent's twist inside its limits.
  void swivel_for_hinge(int j, const Eigen::Vector3f& goal) {
    const int p = s.parent[j];
    if (p < 0 || s.child_count[p] != 1 || s.hinge_bend[j].isZero()) return;
    const int tp = s.limits[p].twist_axis;
    if (s.limits[p].max_rad[tp] - s.limits[p].min_rad[tp] < 0.2f) return;  // parent can hardly twist
    const Eigen::Vector3f axis = (pos[j] - pos[p]).normalized();
    const Eigen::Vector3f bend = rot[p] * s.hinge_bend[j];
    const Eigen::Vector3f want = goal - pos[j];
    const Eigen::Vector3f bend_perp = bend - axis * axis.dot(bend);
    const Eigen::Vector3f want_perp = want - axis * axis.dot(want);
    if (bend_perp.squaredNorm() < 1e-8f || want_perp.squaredNorm() < 1e-4f * want.squaredNorm()) return;
    float angle = std::atan2(axis.dot(bend_perp.cross(want_perp)), bend_perp.dot(want_perp));
    const JointLimits& lim = s.limits[p];
    const int t = lim.twist_axis;
    const float sense = (rot[p] * Eigen::Vector3f::Unit(t)).dot(axis) >= 0.0f ? 1.0f : -1.0f;
    const float twist_now = swing_twist_angles(local[p], t)[t];
    auto outside = [&](float a) {
      const float tw = twist_now + sense * a;
      return std::max(0.0f, std::max(lim.min_rad[t] - tw, tw - lim.max_rad[t]));
    };
    // A goal more than a quarter turn off the bend side: the hinge cannot bend
    // back, so the nearest plane that holds the goal (with the hinge at its
    // straight end) beats a half turn of the parent that would flip it.
    if (angle > 0.5f * kPi) angle -= kPi;
    if (angle < -0.5f * kPi) angle += kPi;
    const float other = angle > 0.0f ? angle - 2.0f * kPi : angle + 2.0f * kPi;
    if (outside(other) < outside(angle)) angle = other;
    // Nearly straight, the plane is ill-defined: turn only in proportion to the bend
    // the triangle parent - j - goal needs (law of cosines), so that a stretched
    // arm does not wind its twist up.
    const float l1 = (pos[j] - pos[p]).norm(), l2 = want.norm(), d = (goal - pos[p]).norm();
    const float cos_inner = std::clamp((l1 * l1 + l2 * l2 - d * d) / (2.0f * l1 * l2 + 1e-12f), -1.0f, 1.0f);
    const float bend_needed = kPi - std::acos(cos_inner);
    angle *= std::min(1.0f, bend_needed / swivel_full_bend);
    angle = std::clamp(angle, -settings.max_step_rad, settings.max_step_rad);
    rotate_by(p, Eigen::Quaternionf(Eigen::AngleAxisf(angle, axis)));
    rot[j] = rot[p] * local[j];
  }
  // Give joint j the root-frame rotation `target` as far as its limits allow.
  void orient(int j, const Eigen::Quaternionf& target) { set_local(j, parent_rot(j).conjugate() * target); }
  // Move the twist that effector joint e would need about its bone beyond its own
  // twist range into e's parent (the forearm takes what the wrist cannot roll),
  // which leaves e's position where it is. Only the excess: a twist the wrist
  // can take stays where the last frame put it.
  void absorb_twist(int e, const Eigen::Quaternionf& target) {
    const int p = s.parent[e];
    const Eigen::Vector3f axis = s.offset_parent[e] / s.bone_length[e];
    // Only along the parent's own twist axis (the forearm), where it is a twist.
    if (std::abs(axis[s.limits[p].twist_axis]) < 0.95f) return;
    const int t = s.limits[e].twist_axis;
    if (std::abs(axis[t]) < 0.95f) return;
    const Eigen::Quaternionf need = rot[p].conjugate() * target;
    const float twist = swing_twist_angles(need, t)[t];
    const JointLimits& lim = s.limits[e];
    const float keep = std::clamp(twist, 0.8f * lim.min_rad[t], 0.8f * lim.max_rad[t]);
    if (twist == keep) return;
    set_local(p, local[p] * Eigen::Quaternionf(Eigen::AngleAxisf(twist - keep, Eigen::Vector3f::Unit(t))));
    pos[e] = pos[p] + rot[p] * s.offset_parent[e];
    rot[e] = rot[p] * local[e];
  }
  void reset_leaves() {
    for (int j = 0; j < s.joint_count; ++j)
      if (s.is_leaf(j)) local[j] = Eigen::Quaternionf::Identity();
  }
};

inline Eigen::Vector3f direction_or(const Eigen::Vector3f& v, const Eigen::Vector3f& fallback) {
  const float n = v.norm();
  return n > 1e-9f ? Eigen::Vector3f(v / n) : fallback;
}

// Residual of the current pose (after fk) against the targets.
inline IkResidual measure(const Work& w, const JointTargets& t) {
  const Skeleton& s = w.s;
  IkResidual r;
  r.tip_m = (w.pos[s.tip] - t.tip_position).norm();
  r.head_position_m = (w.pos[s.head] - t.head_position).norm();
  r.hand_position_m = (w.pos[s.wrist] - t.hand_position).norm();
  r.head_rotation_rad = angle_between(w.rot[s.head], t.head_rotation);
  r.hand_rotation_rad = angle_between(w.rot[s.wrist], t.wrist_rotation);
  return r;
}

// What the solvers minimise: the wrist against its (tip-corrected) goal rather
// than the hand target, so that the fingertip wins when both cannot be met.
inline float cost(const Work& w, const JointTargets& t, bool& converged) {
  const Skeleton& s = w.s;
  const float head_p = (w.pos[s.head] - t.head_position).norm();
  const float wrist_p = (w.pos[s.wrist] - t.wrist_position).norm();
  const float tip_p = (w.pos[s.tip] - t.tip_position).norm();
  const float head_a = angle_between(w.rot[s.head], t.head_rotation);
  const float hand_a = angle_between(w.rot[s.wrist], t.wrist_rotation);
  const SolverSettings& st = w.settings;
  converged = head_p <= st.tolerance_m && wrist_p <= st.tolerance_m && tip_p <= st.tolerance_m &&
              head_a <= st.tolerance_rad && hand_a <= st.tolerance_rad;
  return head_p + wrist_p + tip_p + 0.1f * (head_a + hand_a);
}

}  // namespace deixis::ik::detail
