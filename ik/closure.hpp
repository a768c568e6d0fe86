// Damped least-squares (Levenberg-Marquardt) steps on all body joints at once,
// and the body solve built around them (internal; use IkJob). FABRIK and CCD move
// one joint or one bone at a time; where head and hand pull the shared spine in
// different directions, or an orientation needs twist from several joints at
// once (the head's yaw from spine, neck and head; the hand's roll from the upper
// arm and the forearm), they settle a few millimetres or degrees short. A step
// here is the smallest joint motion that reduces the head and wrist errors
// (position and rotation, 12 rows) together, clamped to the limits, kept only if
// it lowers the error. From the last frame's pose the steps track targets that
// moved a little (tracking); after FABRIK or CCD they close what is left
// (closure). They only refine a pose: the posture comes from the warm start, the
// algorithm, or the fresh-start seeds at the end of this file.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "joint_limits.hpp"
#include "rotation_math.hpp"
#include "ccd.hpp"
#include "fabrik.hpp"
#include "solver_work.hpp"

namespace deixis::ik::detail {

// Radians to metres in the error vector: 1 degree weighs as 1.7 mm.
constexpr float kClosureLeverM = 0.1f;
// Trunk joints move at this weight relative to the branches: the spine bends
// only as much as the head and arm need.
constexpr float kClosureTrunkWeight = 0.5f;

using ClosureError = Eigen::Matrix<float, 12, 1>;

struct ClosureJoints {
  int joint[kMaxJoints];
  bool moves_head[kMaxJoints];
  bool moves_wrist[kMaxJoints];
  float weight[kMaxJoints];
  int count = 0;

  explicit ClosureJoints(const Skeleton& s) {
    for (int k = 0; k < s.trunk.size; ++k) add(s.trunk.joints[k], true, true, kClosureTrunkWeight);
    for (int k = 1; k < s.head_branch.size; ++k) add(s.head_branch.joints[k], true, false, 1.0f);
    for (int k = 1; k < s.arm_branch.size; ++k) add(s.arm_branch.joints[k], false, true, 1.0f);
  }
  void add(int j, bool head, bool wrist, float w) {
    joint[count] = j;
    moves_head[count] = head;
    moves_wrist[count] = wrist;
    weight[count] = w;
    ++count;
  }
};

// [v]x: the matrix of v x (.).
inline Eigen::Matrix3f cross_matrix(const Eigen::Vector3f& v) {
  Eigen::Matrix3f m;
  m << 0.0f, -v.z(), v.y(), v.z(), 0.0f, -v.x(), -v.y(), v.x(), 0.0f;
  return m;
}

// Sums over one branch's joints for the closed-form J W J^T (closure_steps):
// weights, w d, w e (d, e: offsets to the two effectors of a 6x6 block), w e d^T
// and w d.e.
struct BranchSums {
  float sw = 0.0f, sde = 0.0f;
  Eigen::Vector3f sd = Eigen::Vector3f::Zero(), se = Eigen::Vector3f::Zero();
  Eigen::Matrix3f sed = Eigen::Matrix3f::Zero();
  void add(float w, const Eigen::Vector3f& d, const Eigen::Vector3f& e) {
    sw += w;
    sde += w * d.dot(e);
    sd += w * d;
    se += w * e;
    sed.noalias() += w * e * d.transpose();
  }
  // H H^T for H = [-[d]x ; L I] of one effector (d = e): the diagonal 6x6 block.
  void block(Eigen::Matrix<float, 12, 12>& a, int r, int c, float lever) const {
    a.block<3, 3>(r, c) = sde * Eigen::Matrix3f::Identity() - sed;
    a.block<3, 3>(r, c + 3) = -lever * cross_matrix(sd);
    a.block<3, 3>(r + 3, c) = lever * cross_matrix(sd);
    a.block<3, 3>(r + 3, c + 3) = lever * lever * sw * Eigen::Matrix3f::Identity();
  }
  // H W^T for the shared joints (H: head rows, offsets d; W: wrist rows, offsets e),
  // and its transpose, using -[d]x [e]x^T = (d.e) I - e d^T.
  void cross_block(Eigen::Matrix<float, 12, 12>& a, float lever) const {
    Eigen::Matrix<float, 6, 6> m;
    m.block<3, 3>(0, 0) = sde * Eigen::Matrix3f::Identity() - sed;
    m.block<3, 3>(0, 3) = -lever * cross_matrix(sd);
    m.block<3, 3>(3, 0) = lever * cross_matrix(se);
    m.block<3, 3>(3, 3) = lever * lever * sw * Eigen::Matrix3f::Identity();
    a.block<6, 6>(0, 6) = m;
    a.block<6, 6>(6, 0) = m.transpose();
  }
};

// x = A^-1 b for a symmetric positive definite A (Cholesky, written out for the
// fixed size: Eigen's LDLT goes through its blocked kernels here). False if A
// is not positive definite.
template <int N>
inline bool solve_positive_definite(const Eigen::Matrix<float, N, N>& a, const Eigen::Matrix<float, N, 1>& b,
                                    Eigen::Matrix<float, N, 1>& x) {
  Eigen::Matrix<float, N, N> l = Eigen::Matrix<float, N, N>::Zero();
  for (int j = 0; j < N; ++j) {
    float diag = a(j, j);
    for (int k = 0; k < j; ++k) diag -= l(j, k) * l(j, k);
    if (!(diag > 0.0f)) return false;
    l(j, j) = std::sqrt(diag);
    const float inv = 1.0f / l(j, j);
    for (int i = j + 1; i < N; ++i) {
      float v = a(i, j);
      for (int k = 0; k < j; ++k) v -= l(i, k) * l(j, k);
      l(i, j) = v * inv;
    }
  }
  for (int i = 0; i < N; ++i) {  // L z = b
    float v = b(i);
    for (int k = 0; k < i; ++k) v -= l(i, k) * x(k);
    x(i) = v / l(i, i);
  }
  for (int i = N - 1; i >= 0; --i) {  // L^T x = z
    float v = x(i);
    for (int k = i + 1; k < N; ++k) v -= l(k, i) * x(k);
    x(i) = v / l(i, i);
  }
  return x.allFinite();
}

// x = A^-1 b for the closure's A = J W J^T + damping (closure_steps): rows 0-2 head
// position, 3-5 head rotation, 6-8 wrist position, 9-11 wrist rotation. Its
// rotation-rotation blocks are multiples of I ([[ch I, cb I], [cb I, cw I]]: every
// joint turns an effector by the same angle, lever-scaled), so they are eliminated
// in closed form and only the 6 x 6 Schur complement on the position rows is
// factorised (about 2/3 of the time of the 12 x 12 Cholesky). False if A is not
// positive definite (R or the complement is not).
inline bool solve_closure_system(const Eigen::Matrix<float, 12, 12>& a, const Eigen::Matrix<float, 12, 1>& b,
                                 Eigen::Matrix<float, 12, 1>& x) {
  const float ch = a(3, 3), cb = a(3, 9), cw = a(9, 9);
  const float det = ch * cw - cb * cb;
  if (!(ch > 0.0f) || !(det > 0.0f)) return false;
  const float inv_det = 1.0f / det;
  // Q: position rows x rotation columns (6 x 6); br: rotation right-hand side.
  Eigen::Matrix<float, 6, 6> q;
  q.block<3, 3>(0, 0) = a.block<3, 3>(0, 3);
  q.block<3, 3>(0, 3) = a.block<3, 3>(0, 9);
  q.block<3, 3>(3, 0) = a.block<3, 3>(6, 3);
  q.block<3, 3>(3, 3) = a.block<3, 3>(6, 9);
  // Q R^-1: R^-1 = [[cw I, -cb I], [-cb I, ch I]] / det.
  Eigen::Matrix<float, 6, 6> qr;
  qr.leftCols<3>() = (cw * inv_det) * q.leftCols<3>() - (cb * inv_det) * q.rightCols<3>();
  qr.rightCols<3>() = (ch * inv_det) * q.rightCols<3>() - (cb * inv_det) * q.leftCols<3>();
  Eigen::Matrix<float, 6, 6> s;
  s.block<3, 3>(0, 0) = a.block<3, 3>(0, 0);
  s.block<3, 3>(0, 3) = a.block<3, 3>(0, 6);
  s.block<3, 3>(3, 0) = a.block<3, 3>(6, 0);
  s.block<3, 3>(3, 3) = a.block<3, 3>(6, 6);
  s.noalias() -= qr * q.transpose();
  Eigen::Matrix<float, 6, 1> br, bp;
  br << b.segment<3>(3), b.segment<3>(9);
  bp << b.segment<3>(0), b.segment<3>(6);
  bp.noalias() -= qr * br;
  Eigen::Matrix<float, 6, 1> yp;
  if (!solve_positive_definite<6>(s, bp, yp)) return false;
  // y_r = R^-1 (b_r - Q^T y_p)
  const Eigen::Matrix<float, 6, 1> rr = br - q.transpose() * yp;
  x.segment<3>(0) = yp.head<3>();
  x.segment<3>(6) = yp.tail<3>();
  x.segment<3>(3) = (cw * inv_det) * rr.head<3>() - (cb * inv_det) * rr.tail<3>();
  x.segment<3>(9) = (ch * inv_det) * rr.tail<3>() - (cb * inv_det) * rr.head<3>();
  return x.allFinite();
}

// Head position, head rotation, wrist position, wrist rotation (root frame;
// rotations as rotation vectors times the lever).
inline ClosureError closure_error(const Work& w, const JointTargets& t) {
  const Skeleton& s = w.s;
  ClosureError e;
  e.segment<3>(0) = t.head_position - w.pos[s.head];
  e.segment<3>(3) = kClosureLeverM * rotation_vector(t.head_rotation * w.rot[s.head].conjugate());
  e.segment<3>(6) = t.wrist_position - w.pos[s.wrist];
  e.segment<3>(9) = kClosureLeverM * rotation_vector(t.wrist_rotation * w.rot[s.wrist].conjugate());
  return e;
}

// Runs up to `max_steps` accepted-or-rejected steps; leaves w at the best pose
// (fk done). With `stop_when_slow`, also stops once two steps running have each
// removed less than a fifth of the squared error: tracking hands over to the
// algorithm when least squares is stuck (a limit, a far target), not merely slow.
// Returns the steps taken.
inline int closure_steps(Work& w, const JointTargets& t, int max_steps, bool stop_when_slow = false) {
  const Skeleton& s = w.s;
  const ClosureJoints cj(s);
  Eigen::Quaternionf saved[kMaxJoints], saved_rot[kMaxJoints];
  Eigen::Vector3f saved_pos[kMaxJoints];
  ClosureError e = closure_error(w, t);
  float err2 = e.squaredNorm();
  float mu = 1e-2f;
  int steps = 0;
  int slow = 0;
  for (; steps < max_steps && slow < 2; ++steps) {
    bool converged = false;
    cost(w, t, converged);
    if (converged) break;
    // A = J W J^T in closed form. A turn about root-frame axis u at joint j moves
    // an effector at offset d from j by u x d and turns it by u: the position
    // block of J is -[d]x, the rotation block lever * I. Summed over the joints,
    // A needs only sums of w, w d, w d d^T and w |d|^2 per branch (and of the
    // mixed w d.e, w e d^T over the shared trunk).
    Eigen::Vector3f d[kMaxJoints], ev[kMaxJoints];
    BranchSums head, wrist, both;
    for (int k = 0; k < cj.count; ++k) {
      const int j = cj.joint[k];
      const float wk = cj.weight[k];
      d[k] = w.pos[s.head] - w.pos[j];
      ev[k] = w.pos[s.wrist] - w.pos[j];
      if (cj.moves_head[k]) head.add(wk, d[k], d[k]);
      if (cj.moves_wrist[k]) wrist.add(wk, ev[k], ev[k]);
      if (cj.moves_head[k] && cj.moves_wrist[k]) both.add(wk, d[k], ev[k]);
    }
    Eigen::Matrix<float, 12, 12> a;
    head.block(a, 0, 0, kClosureLeverM);
    wrist.block(a, 6, 6, kClosureLeverM);
    both.cross_block(a, kClosureLeverM);
    const float scale = a.trace() / 12.0f + 1e-9f;
    a.diagonal().array() += mu * scale;
    ClosureError y;
    if (!solve_closure_system(a, e, y)) break;

    for (int j = 0; j < s.joint_count; ++j) {
      saved[j] = w.local[j];
      saved_rot[j] = w.rot[j];
      saved_pos[j] = w.pos[j];
    }
    for (int k = 0; k < cj.count; ++k) {
      const int j = cj.joint[k];
      // J_k^T y: -[d]x^T y_p + lever y_r = d x y_p + lever y_r, per effector moved.
      Eigen::Vector3f delta_root = Eigen::Vector3f::Zero();
      if (cj.moves_head[k]) delta_root += d[k].cross(y.segment<3>(0)) + kClosureLeverM * y.segment<3>(3);
      if (cj.moves_wrist[k]) delta_root += ev[k].cross(y.segment<3>(6)) + kClosureLeverM * y.segment<3>(9);
      delta_root *= cj.weight[k];
      const Eigen::Vector3f delta_joint = w.rot[j].conjugate() * delta_root;
      const Eigen::Quaternionf step = quaternion_from_rotation_vector(delta_joint);
      w.local[j] = clamp_to_limits((w.local[j] * step).normalized(), s.limits[j]);
    }
    w.fk();
    const ClosureError e_new = closure_error(w, t);
    const float err2_new = e_new.squaredNorm();
    const bool gained = err2_new < err2;
    if (stop_when_slow) slow = gained && err2_new < 0.8f * err2 ? 0 : slow + 1;
    if (gained) {
      e = e_new;
      err2 = err2_new;
      mu = std::max(1e-5f, mu * 0.3f);
    } else {
      for (int j = 0; j < s.joint_count; ++j) {  // back to the pose before the step, fk included
        w.local[j] = saved[j];
        w.rot[j] = saved_rot[j];
        w.pos[j] = saved_pos[j];
      }
      mu *= 10.0f;
      if (mu > 1e4f) break;
    }
  }
  return steps;
}

// The same for the finger with the wrist pinned (w.pos / w.rot of the wrist set):
// the fingertip's position, 3 rows, over the finger's joints. Leaves the finger's
// FK done; returns the steps taken.
inline int finger_closure_steps(Work& w, const Eigen::Vector3f& tip_goal, float tolerance_m, int max_steps) {
  const Skeleton& s = w.s;
  const Chain& f = s.finger;
  const int tip = f.back();
  Eigen::Quaternionf saved[kMaxChain];
  float err2 = (tip_goal - w.pos[tip]).squaredNorm();
  float mu = 1e-2f;
  int steps = 0;
  int slow = 0;  // as in closure_steps: two slow steps running end it (a tip out of reach)
  for (; steps < max_steps && slow < 2 && err2 > tolerance_m * tolerance_m; ++steps) {
    Eigen::Matrix3f jac[kMaxChain];
    Eigen::Matrix3f a = Eigen::Matrix3f::Zero();
    for (int k = 1; k + 1 < f.size; ++k) {  // f[0], the wrist, is pinned
      const Eigen::Vector3f lever = w.pos[tip] - w.pos[f.joints[k]];
      // Columns: the tip's motion for a turn about each root-frame axis.
      jac[k] = -cross_matrix(lever);
      a.noalias() += jac[k] * jac[k].transpose();
    }
    Eigen::Matrix3f damped = a;
    damped.diagonal().array() += mu * (a.trace() / 3.0f + 1e-12f);
    const Eigen::Vector3f rhs = tip_goal - w.pos[tip];
    Eigen::Vector3f y;
    if (!solve_positive_definite<3>(damped, rhs, y)) break;
    for (int k = 1; k + 1 < f.size; ++k) {
      const int j = f.joints[k];
      saved[k] = w.local[j];
      const Eigen::Vector3f delta_joint = w.rot[j].conjugate() * (jac[k].transpose() * y);
      w.local[j] = clamp_to_limits((w.local[j] * quaternion_from_rotation_vector(delta_joint)).normalized(), s.limits[j]);
    }
    w.chain_fk(f, 1);
    const float err2_new = (tip_goal - w.pos[tip]).squaredNorm();
    slow = err2_new < 0.8f * err2 ? 0 : slow + 1;
    if (err2_new < err2) {
      err2 = err2_new;
      mu = std::max(1e-5f, mu * 0.3f);
    } else {
      for (int k = 1; k + 1 < f.size; ++k) w.local[f.joints[k]] = saved[k];
      w.chain_fk(f, 1);
      mu *= 10.0f;
      if (mu > 1e4f) break;
    }
  }
  return steps;
}

// The selected algorithm's iterations from w's pose, keeping the best pose seen,
// then the closure. Leaves w at the result (fk done); true if converged. `warm`:
// w starts from the last frame's pose.
inline bool solve_body(Work& w, const JointTargets& t, int max_iterations, bool warm, int& iterations, int& closure) {
  const Skeleton& s = w.s;
  bool converged = false;
  float best = cost(w, t, converged);
  Eigen::Quaternionf best_local[kMaxJoints];
  for (int j = 0; j < s.joint_count; ++j) best_local[j] = w.local[j];
  int stalled = 0;
  float previous = best;
  iterations = 0;
  while (!converged && iterations < max_iterations) {
    w.begin_iteration();
    if (w.settings.algorithm == Algorithm::fabrik)
      fabrik_body_iteration(w, t);
    else
      ccd_body_iteration(w, t);
    ++iterations;
    bool now_converged = false;
    const float c = cost(w, t, now_converged);
    if (c < best) {
      best = c;
      converged = now_converged;
      for (int j = 0; j < s.joint_count; ++j) best_local[j] = w.local[j];
    }
    // Stop once an iteration no longer gains a micrometre, three times running.
    stalled = previous - c < 1e-6f ? stalled + 1 : 0;
    previous = c;
    if (stalled >= 3) break;
  }
  for (int j = 0; j < s.joint_count; ++j) w.local[j] = best_local[j];
  w.fk();
  // Warm, a closure that stalls has found the nearest the targets can be met (they
  // are out of reach): stop there rather than spend every step on it each frame.
  closure = converged ? 0 : closure_steps(w, t, w.settings.closure_steps, warm);
  if (closure > 0) cost(w, t, converged);
  return converged;
}

inline bool in_chain(const Chain& c, int j) {
  for (int k = 0; k < c.size; ++k)
    if (c.joints[k] == j) return true;
  return false;
}

// The joint of chain c (past its first) with the widest twist range: the upper arm.
inline int widest_twist_joint(const Skeleton& s, const Chain& c) {
  int best = -1;
  float span = 0.0f;
  for (int k = 1; k + 1 < c.size; ++k) {
    const JointLimits& l = s.limits[c.joints[k]];
    const float sp = l.max_rad[l.twist_axis] - l.min_rad[l.twist_axis];
    if (sp > span) {
      span = sp;
      best = c.joints[k];
    }
  }
  return best;
}

constexpr int kColdRestartSeeds = 2;
// A warm result this far off (cost(): metres, plus 0.1 per radian) tries fresh starts.
constexpr float kFallbackCost = 0.01f;

// Restart seed k: the upper arm turned about its bone by +90 / -90 degrees (within limits).
inline void seed_upper_arm(Work& w, int upper, int k) {
  if (upper < 0) return;
  const JointLimits& l = w.s.limits[upper];
  const float angle = (k == 0 ? 0.5f : -0.5f) * kPi;
  w.local[upper] = clamp_to_limits(
      w.local[upper] * Eigen::Quaternionf(Eigen::AngleAxisf(angle, Eigen::Vector3f::Unit(l.twist_axis))), l);
}

}  // namespace deixis::ik::detail
