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
/// large logits cannot overflow. One exp over the whole matrix.
template <int R, int C>
inline void softmax_columns_in_place(Eigen::Matrix<float, R, C>& m) noexcept {
  const Eigen::Matrix<float, 1, C> column_max = m.colwise().maxCoeff();
  m.rowwise() -= column_max;
  m = m.array().exp().matrix();
  const Eigen::Array<float, 1, C> inverse_sum = m.colwise().sum().array().inverse();
  m.array().rowwise() *= inverse_sum;
}

}  // namespace deixis
