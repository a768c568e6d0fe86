// Rotation helpers shared by the IK solvers and the BVH code. Frame-agnostic:
// every function works in whatever frame its arguments share. Radians.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace deixis::ik {

constexpr float kPi = 3.14159265358979323846f;

inline float deg_to_rad(float deg) { return deg * (kPi / 180.0f); }
inline float rad_to_deg(float rad) { return rad * (180.0f / kPi); }

// The representative with w >= 0, so that the rotation vector has angle <= pi.
inline Eigen::Quaternionf canonical(const Eigen::Quaternionf& q) {
  return q.w() < 0.0f ? Eigen::Quaternionf(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

// atan2(y, x) for x >= 0 (the half-angles of canonical quaternions). Where
// |y| <= 0.01 x (a rotation under 1.15 degrees: most residual and step rotations
// of the solvers) by the series atan(t) = t - t^3/3 + t^5/5 (the next term is
// below 1.5e-13 t), else std::atan2.
inline float atan2_right_half(float y, float x) {
  if (x > 0.0f && std::abs(y) <= 0.01f * x) {
    const float t = y / x, t2 = t * t;
    return t * (1.0f - t2 * (1.0f / 3.0f - t2 * (1.0f / 5.0f)));
  }
  return std::atan2(y, x);
}

// Log map: axis * angle (radians), angle in [0, pi]. atan2 keeps small angles exact.
inline Eigen::Vector3f rotation_vector(const Eigen::Quaternionf& q) {
  const Eigen::Quaternionf c = canonical(q);
  const float s = c.vec().norm();
  if (s < 1e-8f) return 2.0f * c.vec();
  return c.vec() * (2.0f * atan2_right_half(s, c.w()) / s);
}

// Exp map, inverse of rotation_vector.
inline Eigen::Quaternionf quaternion_from_rotation_vector(const Eigen::Vector3f& r) {
  const float angle = r.norm();
  if (angle < 1e-8f) {
    Eigen::Quaternionf q(1.0f, 0.5f * r.x(), 0.5f * r.y(), 0.5f * r.z());
    return q.normalized();
  }
  if (angle < 1e-2f) {
    // Series of cos(angle / 2) and sin(angle / 2) / angle; the next terms are below 1e-13.
    const float a2 = angle * angle;
    const float c = 1.0f - a2 * (1.0f / 8.0f - a2 * (1.0f / 384.0f));
    const float s = 0.5f - a2 * (1.0f / 48.0f - a2 * (1.0f / 3840.0f));
    return Eigen::Quaternionf(c, r.x() * s, r.y() * s, r.z() * s);
  }
  const float s = std::sin(0.5f * angle) / angle;
  return Eigen::Quaternionf(std::cos(0.5f * angle), r.x() * s, r.y() * s, r.z() * s);
}

// Angle of the rotation taking a to b, in [0, pi].
inline float angle_between(const Eigen::Quaternionf& a, const Eigen::Quaternionf& b) {
  const Eigen::Quaternionf d = a.conjugate() * b;
  return 2.0f * atan2_right_half(d.vec().norm(), std::abs(d.w()));
}

// Shortest rotation taking direction a to direction b (any length, non-zero).
// For opposite directions, a half turn about an axis perpendicular to a.
// Written out rather than Quaternion::FromTwoVectors, whose opposite-vector
// branch runs an SVD with dynamic-size temporaries.
inline Eigen::Quaternionf rotation_between(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float na = a.norm(), nb = b.norm();
  if (na < 1e-12f || nb < 1e-12f) return Eigen::Quaternionf::Identity();
  const Eigen::Vector3f u = a / na, v = b / nb;
  const float d = u.dot(v);
  if (d < -0.999999f) {
    Eigen::Vector3f axis = u.cross(Eigen::Vector3f::UnitX());
    if (axis.squaredNorm() < 1e-6f) axis = u.cross(Eigen::Vector3f::UnitY());
    axis.normalize();
    return Eigen::Quaternionf(0.0f, axis.x(), axis.y(), axis.z());
  }
  // q = (1 + d, u x v) normalised is the half-angle form of the rotation.
  const Eigen::Vector3f c = u.cross(v);
  Eigen::Quaternionf q(1.0f + d, c.x(), c.y(), c.z());
  return q.normalized();
}

// Moves from `from` toward `to` by at most max_angle: the per-iteration step cap
// that keeps a solver from flipping a joint in one go.
inline Eigen::Quaternionf cap_rotation_step(const Eigen::Quaternionf& from, const Eigen::Quaternionf& to,
                                            float max_angle) {
  // |cos(angle / 2)| of the step; most steps are small and need no log map.
  if (std::abs(from.dot(to)) >= std::cos(0.5f * max_angle)) return to;
  const Eigen::Quaternionf delta = canonical(from.conjugate() * to);
  const Eigen::Vector3f r = rotation_vector(delta);
  const float angle = r.norm();
  if (angle <= max_angle) return to;
  return (from * quaternion_from_rotation_vector(r * (max_angle / angle))).normalized();
}

// Twist part of q about the unit axis (swing-twist decomposition, q = swing * twist
// = twist' * swing'; the twist is the same in both orders).
inline Eigen::Quaternionf twist_about(const Eigen::Quaternionf& q, const Eigen::Vector3f& axis) {
  const Eigen::Quaternionf c = canonical(q);
  const Eigen::Vector3f p = axis * c.vec().dot(axis);
  Eigen::Quaternionf t(c.w(), p.x(), p.y(), p.z());
  const float n = t.norm();
  if (n < 1e-6f) return Eigen::Quaternionf::Identity();  // a half-turn swing: twist undefined
  t.coeffs() /= n;
  return t;
}

// Rotation R maximising sum w_i v_i . (R u_i), i.e. minimising sum w_i |R u_i - v_i|^2
// for pairs of the same lengths: the best single rotation of a joint for several
// effector points. Solved by fixed-point iteration on the rotation (each step turns
// R by the torque sum w (R u) x v over the alignment sum, after Mueller et al. 2016,
// "A robust method to extract the rotational part of deformations"): no SVD, no
// allocation, well defined when the points are collinear (rank-deficient).
//
// The iteration is capped at max_steps, and the cap matters: a joint's effector
// points lie nearly on one line (the effector and three points 0.1 m about it, seen
// from a joint 0.3 m or more away), so the turn about that line (the twist) is
// weakly determined and each step gains only a few per cent of it. On the demo
// session most solves stop at the cap, on average 38 % short of the optimum (2026-12-15).
// CCD relies on that damping: taking the whole twist (Newton steps) made its
// largest joint change per frame on natural motion 3.6 deg instead of 2.8 and its
// session frames converge less often (91.4 % instead of 92.8 %). Once a step is
// small (under 1e-3 rad), the steps that remain
// are computed in one go from the linearised iteration (the torque after a turn d is
// t - H d, H = align I - sym(A R^T), so step k's torque is B^k t with
// B = I - H / |align|): the same rotation to within 1e-6 rad, without a rotation
// matrix and a sine and cosine per step.
template <int MaxPairs>
struct PointPairs {
  Eigen::Vector3f u[MaxPairs];
  Eigen::Vector3f v[MaxPairs];
  float w[MaxPairs];
  int count = 0;
  void add(const Eigen::Vector3f& from, const Eigen::Vector3f& to, float weight) {
    if (count < MaxPairs && weight > 0.0f) {
      u[count] = from;
      v[count] = to;
      w[count] = weight;
      ++count;
    }
  }
};

template <int MaxPairs>
inline Eigen::Quaternionf best_rotation(const PointPairs<MaxPairs>& pairs, int max_steps = 12) {
  if (pairs.count == 1) return rotation_between(pairs.u[0], pairs.v[0]);
  // A = sum w v u^T; the objective is tr(R^T A).
  Eigen::Matrix3f a = Eigen::Matrix3f::Zero();
  for (int i = 0; i < pairs.count; ++i) a += pairs.w[i] * pairs.v[i] * pairs.u[i].transpose();
  if (!a.allFinite() || a.squaredNorm() < 1e-24f) return Eigen::Quaternionf::Identity();
  Eigen::Quaternionf q = Eigen::Quaternionf::Identity();
  Eigen::Matrix3f r = Eigen::Matrix3f::Identity();
  for (int step = 0; step < max_steps; ++step) {
    if (step > 0) r = q.toRotationMatrix();
    const Eigen::Vector3f torque = r.col(0).cross(a.col(0)) + r.col(1).cross(a.col(1)) + r.col(2).cross(a.col(2));
    const float align = r.col(0).dot(a.col(0)) + r.col(1).dot(a.col(1)) + r.col(2).dot(a.col(2));
    const float inv_align = 1.0f / (std::abs(align) + 1e-9f);
    const Eigen::Vector3f omega = torque * inv_align;
    const float angle2 = omega.squaredNorm();
    if (angle2 < 1e-12f) break;  // under 1e-6 rad
    if (angle2 < 1e-6f) {
      // The remaining steps, linearised: omega_k = B^k omega, B = sym(M) / |align| + (1 - align / |align|) I.
      const Eigen::Matrix3f m = a * r.transpose();
      Eigen::Matrix3f b = (0.5f * inv_align) * (m + m.transpose());
      b.diagonal().array() += 1.0f - align * inv_align;
      Eigen::Vector3f term = omega, total = omega;
      for (int k = step + 1; k < max_steps; ++k) {
        term = b * term;
        if (term.squaredNorm() < 1e-12f) break;  // where the iteration would have stopped
        total += term;
      }
      return (quaternion_from_rotation_vector(total) * q).normalized();
    }
    q = (quaternion_from_rotation_vector(omega) * q).normalized();
  }
  return q;
}

// Rotation matrix R = Rz(z) * Rx(x) * Ry(y) (BVH channel order Zrotation Xrotation
// Yrotation) decomposed into (z, x, y) radians, x in [-pi/2, pi/2].
inline Eigen::Vector3f euler_zxy_from_matrix(const Eigen::Matrix3f& r) {
  const float sx = std::clamp(r(2, 1), -1.0f, 1.0f);
  const float x = std::asin(sx);
  float z = 0.0f;
  float y = 0.0f;
  if (std::abs(sx) < 0.99999f) {
    z = std::atan2(-r(0, 1), r(1, 1));
    y = std::atan2(-r(2, 0), r(2, 2));
  } else {  // gimbal lock: z and y share one axis; put it all in z
    z = std::atan2(r(1, 0), r(0, 0));
  }
  return Eigen::Vector3f(z, x, y);
}

inline Eigen::Matrix3f matrix_from_euler_zxy(const Eigen::Vector3f& zxy) {
  return (Eigen::AngleAxisf(zxy[0], Eigen::Vector3f::UnitZ()) *
          Eigen::AngleAxisf(zxy[1], Eigen::Vector3f::UnitX()) *
          Eigen::AngleAxisf(zxy[2], Eigen::Vector3f::UnitY()))
      .toRotationMatrix();
}

inline bool is_unit_quaternion(const Eigen::Quaternionf& q, float tolerance = 1e-3f) {
  return q.coeffs().allFinite() && std::abs(q.squaredNorm() - 1.0f) <= tolerance;
}

}  // namespace deixis::ik
