#pragma once
// Small fixed-size matrix-vector products, column by column: each step is a
// vectorised axpy over the matrix's rows. At the network's sizes this beats
// Eigen's general product kernels, which zero and pack their operands first,
// and it fixes the summation order, so two code paths that call it on the
// same numbers agree bit for bit.
#include <Eigen/Core>

namespace deixis {

/// y = W x. `y` may be a column of a larger matrix.
template <int R, int C, typename X, typename Y>
inline void mat_vec(const Eigen::Matrix<float, R, C>& w, const Eigen::MatrixBase<X>& x,
                    const Eigen::MatrixBase<Y>& y_out) noexcept {
  auto& y = const_cast<Eigen::MatrixBase<Y>&>(y_out);  // Eigen's idiom for writable expressions
  y = w.col(0) * x(0);
  for (int k = 1; k < C; ++k) y += w.col(k) * x(k);
}

/// y = W x + b.
template <int R, int C, typename X, typename Y>
inline void mat_vec_bias(const Eigen::Matrix<float, R, C>& w, const Eigen::MatrixBase<X>& x,
                         const Eigen::Matrix<float, R, 1>& b, const Eigen::MatrixBase<Y>& y_out) noexcept {
  auto& y = const_cast<Eigen::MatrixBase<Y>&>(y_out);
  y = b;
  for (int k = 0; k < C; ++k) y += w.col(k) * x(k);
}

}  // namespace deixis
