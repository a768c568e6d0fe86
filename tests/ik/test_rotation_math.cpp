// The solvers' small numerical pieces against independent references: the
// small-angle series against double-precision std::atan2 / sin / cos, the
// closure's block elimination against a double LDLT of the whole 12 x 12
// system, and best_rotation's linearised tail against the plain capped
// iteration (Mueller et al. 2016) written out here with the exact exp map.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "ik/closure.hpp"
#include "ik/rotation_math.hpp"

using namespace deixis::ik;
using namespace deixis::ik::detail;  // the closure's internals: solve_closure_system, cross_matrix

TEST_CASE("atan2_right_half equals atan2 on both sides of its series' range", "[ik][rotation]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> x_of(1e-3f, 2.0f), ratio(-0.03f, 0.03f);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const float x = x_of(rng), y = ratio(rng) * x;  // a third inside the series' |y| <= 0.01 x
    const double reference = std::atan2(static_cast<double>(y), static_cast<double>(x));
    worst = std::max(worst, std::abs(atan2_right_half(y, x) - reference) / std::max(std::abs(reference), 1e-30));
  }
  CHECK(worst < 4e-7);  // a few float roundings
  CHECK(atan2_right_half(0.0f, 1.0f) == 0.0f);
  CHECK(atan2_right_half(1.0f, 0.0f) == Approx(M_PI / 2));
}

TEST_CASE("quaternion_from_rotation_vector equals the exact exp map for small and large angles", "[ik][rotation]") {
  std::mt19937 rng(11);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_real_distribution<float> log_angle(-7.0f, 0.5f);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    Eigen::Vector3f axis(n(rng), n(rng), n(rng));
    axis.normalize();
    const float angle = std::pow(10.0f, log_angle(rng));  // 1e-7 .. 3 rad, the series below 1e-2
    const Eigen::Quaternionf q = quaternion_from_rotation_vector(axis * angle);
    const Eigen::Quaterniond reference(Eigen::AngleAxisd(angle, axis.cast<double>()));
    worst = std::max(worst, (q.coeffs().cast<double>() - reference.coeffs()).cwiseAbs().maxCoeff());
  }
  CHECK(worst < 3e-7);
}

TEST_CASE("solve_closure_system equals a double LDLT of the whole closure system", "[ik][closure]") {
  // A = J W J^T + damping with the closure's structure: rows head position,
  // head rotation, wrist position, wrist rotation; each joint turns the head,
  // the wrist or both by the same angle (so the rotation blocks are multiples of I).
  std::mt19937 rng(3);
  std::normal_distribution<float> offset(0.0f, 0.3f);
  std::uniform_real_distribution<float> weight(0.3f, 1.0f);
  const float lever = kClosureLeverM;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix<float, 12, 12> a = Eigen::Matrix<float, 12, 12>::Zero();
    for (int k = 0; k < 12; ++k) {
      const bool head = k < 8, wrist = k < 3 || k >= 8;  // 3 shared trunk joints, 5 head-only, 4 arm-only
      const float w = weight(rng);
      Eigen::Matrix<float, 12, 3> j = Eigen::Matrix<float, 12, 3>::Zero();
      if (head) {
        j.block<3, 3>(0, 0) = -cross_matrix(Eigen::Vector3f(offset(rng), offset(rng), offset(rng)));
        j.block<3, 3>(3, 0) = lever * Eigen::Matrix3f::Identity();
      }
      if (wrist) {
        j.block<3, 3>(6, 0) = -cross_matrix(Eigen::Vector3f(offset(rng), offset(rng), offset(rng)));
        j.block<3, 3>(9, 0) = lever * Eigen::Matrix3f::Identity();
      }
      a.noalias() += w * j * j.transpose();
    }
    a.diagonal().array() += 1e-3f * a.trace() / 12.0f;
    Eigen::Matrix<float, 12, 1> b;
    for (int i = 0; i < 12; ++i) b(i) = offset(rng);
    Eigen::Matrix<float, 12, 1> x;
    REQUIRE(solve_closure_system(a, b, x));
    const Eigen::Matrix<double, 12, 1> reference = a.cast<double>().ldlt().solve(b.cast<double>());
    CHECK((x.cast<double>() - reference).norm() <= 1e-4 * reference.norm());
  }
  // Not positive definite: refused, not solved.
  Eigen::Matrix<float, 12, 12> bad = Eigen::Matrix<float, 12, 12>::Identity();
  bad(3, 3) = bad(4, 4) = bad(5, 5) = -1.0f;
  Eigen::Matrix<float, 12, 1> x, b = Eigen::Matrix<float, 12, 1>::Ones();
  CHECK_FALSE(solve_closure_system(bad, b, x));
}

namespace {
// The capped fixed-point iteration as published, every step with the exact exp map.
Eigen::Quaterniond plain_capped_iteration(const PointPairs<8>& pairs, int max_steps) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  for (int i = 0; i < pairs.count; ++i)
    a += double(pairs.w[i]) * pairs.v[i].cast<double>() * pairs.u[i].cast<double>().transpose();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int step = 0; step < max_steps; ++step) {
    const Eigen::Matrix3d r = q.toRotationMatrix();
    const Eigen::Vector3d torque = r.col(0).cross(a.col(0)) + r.col(1).cross(a.col(1)) + r.col(2).cross(a.col(2));
    const double align = r.col(0).dot(a.col(0)) + r.col(1).dot(a.col(1)) + r.col(2).dot(a.col(2));
    const Eigen::Vector3d omega = torque / (std::abs(align) + 1e-9);
    if (omega.norm() < 1e-6) break;
    q = (Eigen::Quaterniond(Eigen::AngleAxisd(omega.norm(), omega.normalized())) * q).normalized();
  }
  return q;
}
}  // namespace

TEST_CASE("best_rotation's linearised tail gives the capped iteration's rotation", "[ik][rotation]") {
  // A CCD joint's points: an effector 0.3-0.6 m away and three points 0.1 m about
  // it, matched to targets a little turned and moved (the case the cap is for).
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_real_distribution<float> reach(0.3f, 0.6f), turn(0.0f, 0.3f);
  double worst = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3f effector = Eigen::Vector3f(n(rng), n(rng), n(rng)).normalized() * reach(rng);
    const Eigen::Quaternionf goal_turn(Eigen::AngleAxisf(turn(rng), Eigen::Vector3f(n(rng), n(rng), n(rng)).normalized()));
    const Eigen::Vector3f goal_shift(0.02f * n(rng), 0.02f * n(rng), 0.02f * n(rng));
    PointPairs<8> pairs;
    pairs.add(effector, goal_turn * effector + goal_shift, 1.0f);
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3f p = effector + 0.1f * Eigen::Vector3f::Unit(axis);
      pairs.add(p, goal_turn * p + goal_shift, 0.5f);
    }
    const Eigen::Quaterniond got = best_rotation(pairs).cast<double>();
    const Eigen::Quaterniond reference = plain_capped_iteration(pairs, 12);
    worst = std::max(worst, got.angularDistance(reference));
  }
  CHECK(worst < 2e-5);  // the comment in rotation_math.hpp says 1e-6 rad on the demo session
}
