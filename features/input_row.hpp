#pragma once
// One network input row: [a0..a11, theta, phi, d, scale] (16 floats).
#include <Eigen/Core>

#include "angle_features.hpp"

namespace deixis {

inline constexpr int kInputRowSize = 16;
inline constexpr int kAngleFeatureCount = 12;
inline constexpr int kTargetFeatureOffset = 12;
inline constexpr int kScaleOffset = 15;

using InputRow = Eigen::Matrix<float, 1, kInputRowSize>;

/// What the features need of a person at one frame, in their root frame
/// (metres). The hand's own pose does not enter the input features.
struct PoseSample_root {
  Eigen::Vector3f head = Eigen::Vector3f::Zero();
  Eigen::Vector3f head_forward = Eigen::Vector3f::UnitZ();  ///< any length
  Eigen::Vector3f fingertip = Eigen::Vector3f::Zero();
};

/// `scale` is the value the network sees: the body scale when touching, 1
/// when pointing (see scale.hpp).
inline InputRow make_input_row(const PoseSample_root& pose, const Eigen::Vector3f& target_root,
                               float scale) noexcept {
  InputRow row;
  const InputFeatures f = input_features(pose.head, pose.head_forward, pose.fingertip, target_root);
  row.head<kAngleFeatureCount>() = f.angles.transpose();
  row.segment<3>(kTargetFeatureOffset) = f.target.transpose();
  row(kScaleOffset) = scale;
  return row;
}

}  // namespace deixis
