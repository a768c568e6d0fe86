#pragma once
// Element-wise activations, vectorised through Eigen's float kernels.
#include <Eigen/Core>

namespace deixis {

/// ELU with alpha = 1: x for x > 0, exp(x) - 1 otherwise.
template <typename Derived>
inline void elu_in_place(Eigen::ArrayBase<Derived>& x) noexcept {
  x = (x > 0.0f).select(x, x.exp() - 1.0f);
}

/// Softmax of each column, with the column maximum subtracted first so that
/// large logits cannot overflow.
template <typename Derived>
inline void softmax_columns_in_place(Eigen::MatrixBase<Derived>& m) noexcept {
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    auto col = m.col(c);
    col.array() = (col.array() - col.maxCoeff()).exp();
    col /= col.sum();
  }
}

}  // namespace deixis
