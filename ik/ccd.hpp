// CCD iterations with joint limits (internal; use IkJob). From the effectors
// inwards, each joint takes the rotation about itself that best brings its
// effectors' points (position, and three points along the target axes) onto the
// targets, capped and clamped at once.
#pragma once

#include "rotation_math.hpp"
#include "solver_work.hpp"

namespace deixis::ik::detail {

using EffectorPairs = PointPairs<8>;

inline void ccd_add_effector(const Work& w, EffectorPairs& pairs, int j, int e, const Eigen::Vector3f& goal,
                             const Eigen::Quaternionf& goal_rotation, float weight) {
  const SolverSettings& st = w.settings;
  pairs.add(w.pos[e] - w.pos[j], goal - w.pos[j], weight);
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3f lever = Eigen::Vector3f::Unit(a) * st.orientation_lever_m;
    pairs.add(w.pos[e] + w.rot[e] * lever - w.pos[j], goal + goal_rotation * lever - w.pos[j],
              weight * st.orientation_weight);
  }
}

// Finger with the wrist pinned at the hand target: one CCD sweep, last joint first.
inline void ccd_finger_iteration(Work& w, const Eigen::Vector3f& tip_goal) {
  const Chain& f = w.s.finger;
  const int tip = f.back();
  for (int k = f.size - 2; k >= 1; --k) {
    const int j = f.joints[k];
    const Eigen::Vector3f from = w.pos[tip] - w.pos[j];
    const Eigen::Vector3f to = tip_goal - w.pos[j];
    if (from.squaredNorm() > 1e-16f && to.squaredNorm() > 1e-16f)
      w.rotate_by(j, rotation_between(from, to));
    w.chain_fk(f, k + 1);
  }
}

// Within the iteration only the chains that carry the effectors are brought up to
// date after each joint (the same products as forward_kinematics, so the same
// numbers); the other joints (the resting arm, the finger) wait for the fk() at
// the end.
inline void ccd_body_iteration(Work& w, const JointTargets& t) {
  const Skeleton& s = w.s;
  const SolverSettings& st = w.settings;
  const Chain& hb = s.head_branch;
  const Chain& ab = s.arm_branch;
  const Chain& tr = s.trunk;

  w.orient(s.wrist, t.wrist_rotation);
  for (int k = ab.size - 2; k >= 1; --k) {
    const int j = ab.joints[k];
    EffectorPairs pairs;
    ccd_add_effector(w, pairs, j, s.wrist, t.wrist_position, t.wrist_rotation, 1.0f);
    w.rotate_by(j, best_rotation(pairs));
    w.chain_fk(ab, k + 1);
  }
  w.orient(s.head, t.head_rotation);
  for (int k = hb.size - 2; k >= 1; --k) {
    const int j = hb.joints[k];
    EffectorPairs pairs;
    ccd_add_effector(w, pairs, j, s.head, t.head_position, t.head_rotation, 1.0f);
    w.rotate_by(j, best_rotation(pairs));
    w.chain_fk(hb, k + 1);
  }
  // Shared joints, the sub-base included: both effectors, weighted.
  for (int k = tr.size - 1; k >= 0; --k) {
    const int j = tr.joints[k];
    EffectorPairs pairs;
    ccd_add_effector(w, pairs, j, s.head, t.head_position, t.head_rotation, st.head_weight);
    ccd_add_effector(w, pairs, j, s.wrist, t.wrist_position, t.wrist_rotation, st.hand_weight);
    w.rotate_by(j, best_rotation(pairs));
    w.chain_fk(tr, k + 1);
    w.chain_fk(hb, 1);
    w.chain_fk(ab, 1);
  }
  w.orient(s.wrist, t.wrist_rotation);
  w.orient(s.head, t.head_rotation);
  w.fk();
}

}  // namespace deixis::ik::detail
