// FABRIK iterations with joint limits (internal; use IkJob). Positions are reached
// forwards from the effectors; the backward pass turns them into joint rotations,
// each capped and clamped, so the limits hold after every iteration.
#pragma once

#include <algorithm>
#include <cmath>

#include "rotation_math.hpp"
#include "solver_work.hpp"

namespace deixis::ik::detail {

// The bone into effector joint e, pointing along `bone_dir` (root frame), bent
// as far as e's limits allow when e has the rotation `end_rotation`: the forward
// pass then places the parent where the effector's rotation can still be met.
inline Eigen::Vector3f limit_bone_into_effector(const Work& w, int e, const Eigen::Quaternionf& end_rotation,
                                                const Eigen::Vector3f& bone_dir) {
  const Eigen::Vector3f rest = w.s.offset_parent[e] / w.s.bone_length[e];
  const Eigen::Vector3f in_e = end_rotation.conjugate() * bone_dir;
  // With e's local rotation L, the bone seen from e is L^-1 * rest.
  const Eigen::Quaternionf local = rotation_between(rest, in_e).conjugate();
  const Eigen::Quaternionf allowed = clamp_to_limits(local, w.s.limits[e]);
  return end_rotation * (allowed.conjugate() * rest);
}

// Forward reach along chain c from its end (placed at `end_goal`, with rotation
// `end_rotation` if given) back to c[1]; returns where c[0] would go.
inline Eigen::Vector3f fabrik_reach_back(Work& w, const Chain& c, const Eigen::Vector3f& end_goal,
                                         const Eigen::Quaternionf* end_rotation = nullptr) {
  const Skeleton& s = w.s;
  w.reach[c.back()] = end_goal;
  for (int k = c.size - 2; k >= 0; --k) {
    const int j = c.joints[k], next = c.joints[k + 1];
    const Eigen::Vector3f fallback = -(w.rot[j] * s.offset_parent[next]).normalized();
    Eigen::Vector3f back = direction_or(w.pos[j] - w.reach[next], fallback);
    if (end_rotation && k == c.size - 2) {
      back = -limit_bone_into_effector(w, next, *end_rotation, -back);
    }
    const Eigen::Vector3f p = w.reach[next] + s.bone_length[next] * back;
    if (k == 0) return p;  // the chain's base is placed by its parent, not here
    w.reach[j] = p;
  }
  return end_goal;
}

// Where hinge joint `mid` (the elbow) goes so that `end` (the wrist) lands on
// `goal` from joint `base` (the shoulder): on the circle the two bone lengths
// allow (law of cosines), or straight towards the goal beyond reach. On the
// circle, the point nearest `hint` (the forward pass's elbow) whose bend plane the
// shoulder can reach within its twist limits: the swivel is FABRIK's, the
// triangle and the feasibility check are what keep the arm from creeping to full
// extension or winding its twist into a limit.
inline Eigen::Vector3f two_bone_elbow(const Work& w, int base, int mid, int end, const Eigen::Vector3f& goal,
                                      const Eigen::Vector3f& hint, const Eigen::Quaternionf* end_rotation) {
  const Skeleton& s = w.s;
  const Eigen::Vector3f p0 = w.pos[base];
  const float l1 = s.bone_length[mid], l2 = s.bone_length[end];
  const Eigen::Vector3f to_goal = goal - p0;
  const float dist = to_goal.norm();
  if (dist < 1e-6f) return hint;
  const Eigen::Vector3f n = to_goal / dist;
  const float d = std::clamp(dist, std::abs(l1 - l2) + 1e-5f, l1 + l2);
  const float along = (l1 * l1 - l2 * l2 + d * d) / (2.0f * d);
  const float radius = std::sqrt(std::max(0.0f, l1 * l1 - along * along));
  Eigen::Vector3f side = hint - p0;
  side -= n * n.dot(side);
  if (side.norm() < 1e-7f) side = w.pos[mid] - p0 - n * n.dot(w.pos[mid] - p0);
  if (side.norm() < 1e-7f || radius < 1e-4f) return p0 + n * l1;
  const Eigen::Vector3f a = side.normalized(), b = n.cross(a);
  const Eigen::Vector3f centre = p0 + n * along;

  // Shoulder twist each candidate needs: the swing from rest takes the hinge's
  // bend direction somewhere around the upper arm; the twist must turn it onto
  // the goal's side.
  const JointLimits& lim = s.limits[base];
  const int t = lim.twist_axis;
  const Eigen::Vector3f rest_bone = s.offset_parent[mid] / l1;
  const float sense = Eigen::Vector3f::Unit(t).dot(rest_bone) >= 0.0f ? 1.0f : -1.0f;
  const Eigen::Quaternionf to_parent = w.parent_rot(base).conjugate();
  const float margin = deg_to_rad(2.0f);
  auto elbow_at = [&](float phi) { return Eigen::Vector3f(centre + radius * (std::cos(phi) * a + std::sin(phi) * b)); };
  auto violation_at = [&](float phi) {
    const Eigen::Vector3f elbow = elbow_at(phi);
    const Eigen::Vector3f upper = (to_parent * (elbow - p0)).normalized();
    const Eigen::Vector3f bend = rotation_between(rest_bone, upper) * s.hinge_bend[mid];
    Eigen::Vector3f need = to_parent * (goal - elbow);
    need -= upper * upper.dot(need);
    const float twist = sense * std::atan2(upper.dot(bend.cross(need)), bend.dot(need));
    float v = std::max(0.0f, std::max(lim.min_rad[t] + margin - twist, twist - (lim.max_rad[t] - margin)));
    if (end_rotation) {  // and the forearm must leave the wrist inside its swing limits
      const Eigen::Vector3f wrist_rest = s.offset_parent[end] / l2;
      const Eigen::Vector3f in_wrist = end_rotation->conjugate() * (goal - elbow).normalized();
      const Eigen::Quaternionf local = rotation_between(wrist_rest, in_wrist).conjugate();
      v += angle_between(local, clamp_to_limits(local, s.limits[end]));
    }
    return v;
  };
  if (violation_at(0.0f) == 0.0f) return elbow_at(0.0f);
  // Walk out from the hint both ways to the first feasible candidate, bisect back
  // to the edge of the feasible arc, and take the nearer edge: the elbow then moves
  // continuously as the targets do.
  // Candidates 2.8, 5.6, 11.25, 22.5, 45, 67.5 ... 180 degrees out: fine near the
  // hint (a feasible arc can be narrow), coarse further away.
  constexpr int kCandidates = 11;
  constexpr float kOut[kCandidates] = {kPi / 64, kPi / 32, kPi / 16, kPi / 8, 2 * kPi / 8, 3 * kPi / 8,
                                       4 * kPi / 8, 5 * kPi / 8, 6 * kPi / 8, 7 * kPi / 8, kPi};
  float best_phi = 0.0f, best_violation = violation_at(0.0f);
  float edge[2] = {0.0f, 0.0f};
  bool found[2] = {false, false};
  for (int side_index = 0; side_index < 2; ++side_index) {
    const float sign = side_index == 0 ? 1.0f : -1.0f;
    for (int k = 0; k < kCandidates && !found[side_index]; ++k) {
      const float phi = sign * kOut[k];
      const float v = violation_at(phi);
      if (v < best_violation) {
        best_violation = v;
        best_phi = phi;
      }
      if (v == 0.0f) {
        float inside = phi, outside = k == 0 ? 0.0f : sign * kOut[k - 1];
        for (int i = 0; i < 6; ++i) {
          const float m = 0.5f * (inside + outside);
          (violation_at(m) == 0.0f ? inside : outside) = m;
        }
        edge[side_index] = inside;
        found[side_index] = true;
      }
    }
  }
  // Of the two edges, the one nearer where the elbow is now (continuity frame to
  // frame under warm start).
  const Eigen::Vector3f now = w.pos[mid] - centre;
  const float phi_now = std::atan2(b.dot(now), a.dot(now));
  auto gap = [&](float phi) { return std::abs(std::remainder(phi - phi_now, 2.0f * kPi)); };
  if (found[0] && (!found[1] || gap(edge[0]) <= gap(edge[1]))) return elbow_at(edge[0]);
  if (found[1]) return elbow_at(edge[1]);
  return elbow_at(best_phi);
}

// Finger with the wrist pinned at the hand target: one FABRIK iteration.
inline void fabrik_finger_iteration(Work& w, const Eigen::Vector3f& tip_goal) {
  const Chain& f = w.s.finger;
  if (f.size < 3) return;  // the tip hangs straight off the wrist: nothing to turn
  // Joint f[1] is fixed by the wrist: reach back to f[2] only.
  Chain tail;
  tail.size = f.size - 1;
  for (int k = 0; k < tail.size; ++k) tail.joints[k] = f.joints[k + 1];
  fabrik_reach_back(w, tail, tip_goal);
  for (int k = 1; k + 1 < f.size; ++k) {
    if (k >= 2) w.swivel_for_hinge(f.joints[k], w.reach[f.joints[k + 1]]);
    w.aim(f.joints[k], f.joints[k + 1], w.reach[f.joints[k + 1]]);
  }
}

// Head and wrist share the spine: both branches reach back to the sub-base, which
// goes to the weighted mean of the two; the trunk then reaches back to the root.
inline void fabrik_body_iteration(Work& w, const JointTargets& t) {
  const Skeleton& s = w.s;
  const SolverSettings& st = w.settings;
  const Chain& hb = s.head_branch;
  const Chain& ab = s.arm_branch;
  const Chain& tr = s.trunk;
  const int sb = s.sub_base;

  const Eigen::Vector3f sub_from_head = fabrik_reach_back(w, hb, t.head_position, &t.head_rotation);
  const Eigen::Vector3f sub_from_hand = fabrik_reach_back(w, ab, t.wrist_position, &t.wrist_rotation);
  const float wsum = st.head_weight + st.hand_weight;
  w.reach[sb] = (st.head_weight * sub_from_head + st.hand_weight * sub_from_hand) / wsum;
  if (tr.size >= 2) fabrik_reach_back(w, tr, w.reach[sb]);

  // Backward: root stays, each joint aims at the next forward position.
  // Each spine joint takes its share of the bend that remains (1/3, 1/2, 1 for
  // three), so the spine curves evenly instead of zig-zagging between limits.
  for (int k = 0; k + 1 < tr.size; ++k)
    w.aim(tr.joints[k], tr.joints[k + 1], w.reach[tr.joints[k + 1]],
          1.0f / static_cast<float>(tr.size - 1 - k));

  // The sub-base is one rigid body with two children: the rotation that best
  // points both of them (Kabsch on the two bone directions).
  const int n1 = hb.joints[1], c1 = ab.joints[1];
  PointPairs<3> pairs;
  const Eigen::Vector3f u_head = w.rot[sb] * s.offset_parent[n1];
  const Eigen::Vector3f u_hand = w.rot[sb] * s.offset_parent[c1];
  pairs.add(u_head, direction_or(w.reach[n1] - w.pos[sb], u_head.normalized()) * s.bone_length[n1], st.head_weight);
  pairs.add(u_hand, direction_or(w.reach[c1] - w.pos[sb], u_hand.normalized()) * s.bone_length[c1], st.hand_weight);
  // A third pair ties the sub-base's forward axis to its parent's, so that the
  // arm does not twist the chest into its limits (the twist about the spine is
  // otherwise set by the clavicle alone).
  const Eigen::Vector3f fwd = Eigen::Vector3f::UnitZ() * 0.1f;
  pairs.add(w.rot[sb] * fwd, w.parent_rot(sb) * fwd, st.chest_stiffness);
  w.rotate_by(sb, best_rotation(pairs));
  for (int c : {n1, c1}) {
    w.pos[c] = w.pos[sb] + w.rot[sb] * s.offset_parent[c];
    w.rot[c] = w.rot[sb] * w.local[c];
  }

  for (int k = 1; k + 1 < hb.size; ++k) {
    if (k >= 2) w.swivel_for_hinge(hb.joints[k], w.reach[hb.joints[k + 1]]);
    w.aim(hb.joints[k], hb.joints[k + 1], w.reach[hb.joints[k + 1]]);
  }
  if (hb.size >= 3) w.absorb_twist(s.head, t.head_rotation);
  w.orient(s.head, t.head_rotation);

  // A hinge just before the wrist (the elbow) closes the chain exactly: its place
  // on the circle of elbow positions that put the wrist on the goal is the one
  // nearest the forward pass's elbow (FABRIK picks the swivel, the triangle the
  // bend), so the arm does not creep towards full extension.
  const int n_arm = ab.size;
  const bool two_bone_close = n_arm >= 4 && !s.hinge_bend[ab.joints[n_arm - 2]].isZero();
  for (int k = 1; k + 1 < n_arm; ++k) {
    const int j = ab.joints[k], next = ab.joints[k + 1];
    if (two_bone_close && k == n_arm - 3) {
      w.reach[next] = two_bone_elbow(w, j, next, ab.joints[n_arm - 1], t.wrist_position, w.reach[next], &t.wrist_rotation);
    }
    if (k >= 2) w.swivel_for_hinge(j, w.reach[next]);
    w.aim(j, next, w.reach[next]);
  }  if (ab.size >= 3) w.absorb_twist(s.wrist, t.wrist_rotation);
  w.orient(s.wrist, t.wrist_rotation);

  w.fk();
}

}  // namespace deixis::ik::detail
