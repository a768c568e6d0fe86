#pragma once
// Left-handed users through a right-handed model: mirror the scene about the
// root's sagittal plane (x -> -x in the root frame), run the model, mirror the
// result back. The mirror is its own inverse.
#include <Eigen/Core>

namespace deixis {

inline Eigen::Vector3f mirror_sagittal(const Eigen::Vector3f& p_root) noexcept {
  return {-p_root.x(), p_root.y(), p_root.z()};
}

/// M R M with M = diag(-1, 1, 1): keeps a proper rotation proper.
inline Eigen::Matrix3f mirror_sagittal(const Eigen::Matrix3f& r_root) noexcept {
  Eigen::Matrix3f m = r_root;
  m.row(0) = -m.row(0);
  m.col(0) = -m.col(0);
  return m;
}

/// Mirrors a 21-number network output: every 3-vector in it (6D axes,
/// positions, the fingertip in the hand frame) has its x negated.
template <typename Vec21>
inline void mirror_output_sagittal(Vec21& y) noexcept {
  for (int i = 0; i < 21; i += 3) y(i) = -y(i);
}

}  // namespace deixis
