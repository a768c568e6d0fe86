// Features against analytic cases: the spec's definitions worked by hand.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "features/acos_lanes.hpp"
#include "features/angle_features.hpp"
#include "features/convention.hpp"
#include "features/input_row.hpp"
#include "features/mirror.hpp"
#include "features/root_frame.hpp"
#include "features/rotation6d.hpp"
#include "features/scale.hpp"

using namespace deixis;

namespace {
constexpr float kPi = 3.14159265f;
Eigen::Matrix3f random_rotation(std::mt19937& rng) {
  std::normal_distribution<float> n;
  return Eigen::Quaternionf(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}
}  // namespace

TEST_CASE("projections normalise and map a zero projection to zero", "[features]") {
  const Eigen::Vector3f v(3, 5, 4);
  CHECK(project_horizontal(v).isApprox(Eigen::Vector3f(0.6f, 0, 0.8f)));
  CHECK(project_sagittal(v).isApprox(Eigen::Vector3f(0, 5, 4).normalized()));
  CHECK(project_horizontal(Eigen::Vector3f(0, 1, 0)).isZero());
  // A zero projection has dot 0 with anything: unsigned angle pi/2, signed 0.
  CHECK(unsigned_angle(project_horizontal(Eigen::Vector3f(0, 2, 0)), Eigen::Vector3f::UnitX()) == Approx(kPi / 2));
  CHECK(signed_angle(Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY()) == 0.0f);
}

TEST_CASE("signed angle follows the axis by the plain cross product", "[features]") {
  const Eigen::Vector3f z = Eigen::Vector3f::UnitZ(), x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY();
  // z x x = +y: from forward to right is a positive turn about +y.
  CHECK(signed_angle(z, x, y) == Approx(kPi / 2));
  CHECK(signed_angle(x, z, y) == Approx(-kPi / 2));
  CHECK(signed_angle(z, z, y) == Approx(0.0f));
}

TEST_CASE("angle features of a person looking ahead and pointing right", "[features]") {
  // Head at the root, looking along +z; target 45 degrees to the right at eye
  // level; fingertip straight ahead and 45 degrees down.
  const Eigen::Vector3f head(0, 0, 0), forward(0, 0, 1), tip(0, -0.5f, 0.5f), target(1, 0, 1);
  const AngleFeatures a = angle_features(head, forward, tip, target);
  CHECK(a(0) == Approx(-kPi / 4));     // SA(Ph T, Ph F, +y): T x F points down
  CHECK(a(1) == Approx(0.0f));         // T and F level
  CHECK(a(2) == Approx(-kPi / 4));     // SA(Ph T, Ph I, +y): I straight ahead horizontally
  CHECK(a(3) == Approx(kPi / 4));      // Ps T = +z, Ps I 45 deg down: z x (0,-1,1) = +x
  CHECK(a(4) == Approx(0.0f));         // F and I aligned horizontally
  CHECK(a(5) == Approx(kPi / 4));
  CHECK(a(6) == Approx(kPi / 4));      // acos(Ph T . +x)
  CHECK(a(7) == Approx(kPi / 2));      // acos(Ps T . -y)
  CHECK(a(8) == Approx(kPi / 2));
  CHECK(a(9) == Approx(kPi / 4));      // I is 45 degrees from straight down
  CHECK(a(10) == Approx(kPi / 2));
  CHECK(a(11) == Approx(kPi / 2));
}

TEST_CASE("angle features use directions from the head, and are invariant to the head's position", "[features]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3f head(u(rng), u(rng), u(rng)), offset(u(rng), u(rng), u(rng));
    const Eigen::Vector3f f(u(rng), u(rng), 1), tip = head + Eigen::Vector3f(u(rng), u(rng), u(rng));
    const Eigen::Vector3f target = head + Eigen::Vector3f(u(rng), u(rng), 2);
    const AngleFeatures a = angle_features(head, f, tip, target);
    const AngleFeatures b = angle_features(head + offset, 3.0f * f, tip + offset, target + offset);
    // acos is ill-conditioned near 0 and pi, hence the float tolerance.
    CHECK((a - b).cwiseAbs().maxCoeff() < 1e-3f);
  }
}

TEST_CASE("acos_lanes is within 3.5e-7 rad of acos over [-1, 1], steep ends included", "[features]") {
  // Reference: acos in double of the same float input.
  std::vector<float> xs;
  for (int k = -200000; k <= 200000; ++k) xs.push_back(static_cast<float>(k) / 200000.0f);
  for (float d = 1e-7f; d < 0.1f; d *= 1.01f) {
    for (float e : {1.0f - d, -1.0f + d, 0.5f + d, 0.5f - d, -0.5f + d, -0.5f - d}) xs.push_back(e);
  }
  double worst = 0.0;
  for (std::size_t k = 0; k + 16 <= xs.size(); k += 16) {
    float x[16], a[16];
    for (int j = 0; j < 16; ++j) x[j] = xs[k + static_cast<std::size_t>(j)];
    acos_lanes<16>(x, a);
    for (int j = 0; j < 16; ++j) worst = std::max(worst, std::abs(a[j] - std::acos(static_cast<double>(x[j]))));
  }
  CHECK(worst < 3.5e-7);
  const float ends[4] = {-1.0f, 1.0f, 0.0f, 0.5f};
  float a[4];
  acos_lanes<4>(ends, a);
  CHECK(a[0] == Approx(kPi).margin(4e-7));
  CHECK(a[1] == 0.0f);
  CHECK(a[2] == Approx(kPi / 2).margin(2e-7));
  CHECK(a[3] == Approx(kPi / 3).margin(2e-7));
}

TEST_CASE("normalize2_lanes divides by the length and maps a zero vector to zero", "[features]") {
  float u[8] = {3, 0, -1e-20f, 0, 1, 5, -2, 1e20f}, w[8] = {4, 0, 0, -2, 1, -12, 0, 1e20f};
  const float u0[8] = {3, 0, -1e-20f, 0, 1, 5, -2, 1e20f}, w0[8] = {4, 0, 0, -2, 1, -12, 0, 1e20f};
  normalize2_lanes<8>(u, w);
  for (int k = 0; k < 8; ++k) {
    const float n = std::sqrt(u0[k] * u0[k] + w0[k] * w0[k]);  // the scalar expression, rounded alike
    CHECK(u[k] == (n > 0.0f ? u0[k] / n : 0.0f));
    CHECK(w[k] == (n > 0.0f ? w0[k] / n : 0.0f));
  }
}

TEST_CASE("input_features equals the definitions of the angle and target features", "[features]") {
  // The paper's features written out from the definitions (std::acos),
  // against the lane form, on random poses and on degenerate ones (a zero
  // projection: the fingertip straight above the head, the target above the
  // root, the head looking straight up).
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY();
  const auto definition = [&](const Eigen::Vector3f& head, const Eigen::Vector3f& f, const Eigen::Vector3f& tip,
                              const Eigen::Vector3f& target) {
    const Eigen::Vector3f t = target - head, i = tip - head;
    const Eigen::Vector3f th = project_horizontal(t), ts = project_sagittal(t), ih = project_horizontal(i),
                          is = project_sagittal(i), fh = project_horizontal(f), fs = project_sagittal(f);
    Eigen::Matrix<float, 15, 1> a;
    a << signed_angle(th, fh, y), signed_angle(ts, fs, x), signed_angle(th, ih, y), signed_angle(ts, is, x),
        signed_angle(fh, ih, y), signed_angle(fs, is, x), unsigned_angle(th, x), unsigned_angle(ts, -y),
        unsigned_angle(ih, x), unsigned_angle(is, -y), unsigned_angle(fh, x), unsigned_angle(fs, -y),
        target_feature(target);
    return a;
  };
  // Where the compiler contracts a * b + c * d into an fma (AArch64, or an
  // x86 build with FMA) the definitions' and the lanes' dot products may
  // round differently by a few ulp, which acos turns into up to
  // sqrt(2 x 6e-7) = 1.1e-3 rad where it is steep (a cosine near +-1); the
  // bound allows for that conditioning. Without contraction (the x86-64
  // baseline) the dots are the same floats and only the acos differs.
  const auto conditioned = [](float angle) {
    constexpr float kDot = 6e-7f;  // 5 ulp of a cosine near 1
    return 4e-7f + std::min(kDot / std::max(std::abs(std::sin(angle)), 1e-30f), std::sqrt(2.0f * kDot));
  };
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  float worst = 0.0f, worst_conditioned = 0.0f;
  for (int k = 0; k < 2000; ++k) {
    Eigen::Vector3f head(u(rng), u(rng) + 1.5f, u(rng)), f(u(rng), u(rng), u(rng));
    Eigen::Vector3f tip = head + Eigen::Vector3f(u(rng), u(rng), u(rng)), target(2 * u(rng), u(rng), 2 * u(rng));
    if (k % 7 == 1) tip = head + Eigen::Vector3f(0, 0.3f, 0);
    if (k % 7 == 2) target = Eigen::Vector3f(0, 1.2f, 0);
    if (k % 7 == 3) f = Eigen::Vector3f(0, 1, 0);
    if (k % 7 == 4) tip = head + 0.4f * (target - head).normalized();  // I along T: angle 0
    const InputFeatures lanes = input_features(head, f, tip, target);
    Eigen::Matrix<float, 15, 1> got;
    got << lanes.angles, lanes.target;
    const Eigen::Matrix<float, 15, 1> want = definition(head, f, tip, target);
    for (int j = 0; j < 15; ++j) {
      const float d = std::abs(got(j) - want(j));
      worst = std::max(worst, d);
      if (j != 14) worst_conditioned = std::max(worst_conditioned, d / conditioned(want(j)));
    }
    CHECK(std::abs(got(14) - want(14)) == 0.0f);  // d: the same norm
  }
  CHECK(worst_conditioned <= 1.0f);
#if defined(__x86_64__) && !defined(__FMA__)
  CHECK(worst < 4e-7f);
#endif
}

TEST_CASE("target feature is relative to the root, phi from +y, distance capped at 1 m", "[features]") {
  TargetFeature t = target_feature(Eigen::Vector3f(0, 0, 1.5f));
  CHECK(t(0) == Approx(kPi / 2));
  CHECK(t(1) == Approx(kPi / 2));
  CHECK(t(2) == Approx(1.0f));
  t = target_feature(Eigen::Vector3f(0.3f, -0.3f, 0.0f));
  CHECK(t(0) == Approx(0.0f));  // straight to the right
  CHECK(t(1) == Approx(kPi));   // straight down: Ps = -y, angle from +y is pi
  CHECK(t(2) == Approx(std::sqrt(0.18f)));
}

TEST_CASE("input row layout: 12 angles, theta, phi, d, scale", "[features]") {
  PoseSample_root p;
  p.head = Eigen::Vector3f(0, 0, 0);
  p.fingertip = Eigen::Vector3f(0.2f, -0.3f, 0.4f);
  const Eigen::Vector3f target(0.5f, 0.2f, 1.2f);
  const InputRow row = make_input_row(p, target, 0.9f);
  CHECK((row.head<12>().transpose() - angle_features(p.head, p.head_forward, p.fingertip, target)).isZero());
  CHECK((row.segment<3>(12).transpose() - target_feature(target)).isZero());
  CHECK(row(15) == 0.9f);
}

TEST_CASE("6D: forward then up; the raw decoding is the official one", "[features]") {
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Matrix3f r = random_rotation(rng);
    const Vector6f v = rotation_to_6d(r);
    const Eigen::Vector3f forward = r.col(2), up = r.col(1);
    CHECK((v.head<3>() - forward).norm() < 1e-6f);
    CHECK((v.tail<3>() - up).norm() < 1e-6f);
    CHECK(rotation_from_6d_orthonormal(v).isApprox(r, 1e-5f));
    CHECK(rotation_from_6d_raw(2.0f * v.head<3>(), 0.5f * v.tail<3>()).isApprox(r, 1e-5f));
  }
  // Non-orthogonal input: raw keeps u as given (normalised); the
  // orthonormal version gives a proper rotation keeping f.
  const Eigen::Vector3f f(0, 0, 1), u(0, 1, 0.5f);
  const Eigen::Matrix3f raw = rotation_from_6d_raw(f, u);
  CHECK(raw.col(1).isApprox(u.normalized()));
  CHECK(raw.col(0).isApprox(u.normalized().cross(f)));
  const Eigen::Matrix3f ortho = rotation_from_6d_orthonormal(f, u);
  CHECK((ortho.transpose() * ortho).isIdentity(1e-6f));
  CHECK(ortho.determinant() == Approx(1.0f));
  CHECK(ortho.col(2).isApprox(f));
  // Degenerate: parallel or zero axes still give a rotation, not NaN.
  CHECK(rotation_from_6d_orthonormal(f, f).allFinite());
  CHECK(rotation_from_6d_orthonormal(Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()).determinant() ==
        Approx(1.0f));
}

TEST_CASE("root frame: yaw 0 faces +z, yaw 90 faces +x; round trips", "[features]") {
  RootFrame root;
  root.origin_world = Eigen::Vector3f(1, 1.6f, -2);
  root.yaw = kPi / 2;
  CHECK(root.point_to_world(Eigen::Vector3f(0, 0, 1)).isApprox(Eigen::Vector3f(2, 1.6f, -2)));
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-3, 3);
  for (int i = 0; i < 20; ++i) {
    root.yaw = u(rng);
    const Eigen::Vector3f p(u(rng), u(rng), u(rng));
    CHECK(root.point_to_root(root.point_to_world(p)).isApprox(p, 1e-5f));
    const Eigen::Matrix3f r = random_rotation(rng);
    CHECK(root.rotation_to_root(root.rotation_to_world(r)).isApprox(r, 1e-5f));
  }
  // Calibration from a standing pose takes the heading and ignores pitch.
  const float yaw = 0.7f, pitch = -0.4f;
  const Eigen::Quaternionf head(Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitY()) *
                                Eigen::AngleAxisf(pitch, Eigen::Vector3f::UnitX()));
  const RootFrame cal = calibrate_root(Eigen::Vector3f(0.1f, 1.7f, 0.2f), head);
  CHECK(cal.yaw == Approx(yaw));
  CHECK(cal.origin_world.isApprox(Eigen::Vector3f(0.1f, 1.7f, 0.2f)));
}

TEST_CASE("engine conventions convert at the boundary and round trip", "[features]") {
  std::mt19937 rng(11);
  std::normal_distribution<float> n;
  for (int i = 0; i < 20; ++i) {
    Pose p;
    p.position = Eigen::Vector3f(n(rng), n(rng), n(rng));
    p.rotation = Eigen::Quaternionf(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Pose xr = to_openxr(p), ue = to_unreal(p);
    CHECK(from_openxr(xr).position.isApprox(p.position));
    CHECK(from_openxr(xr).rotation.isApprox(p.rotation));
    CHECK(from_unreal(ue).position.isApprox(p.position, 1e-5f));
    CHECK(from_unreal(ue).rotation.isApprox(p.rotation));
    CHECK(from_unity(to_unity(p)).position == p.position);
    // Each convention's own forward axis lands on the model's forward axis.
    const Eigen::Vector3f model_forward = p.rotation * Eigen::Vector3f::UnitZ();
    CHECK(point_from_openxr(xr.rotation * -Eigen::Vector3f::UnitZ()).isApprox(model_forward, 1e-5f));
    CHECK((point_from_unreal(ue.rotation * Eigen::Vector3f::UnitX()) * kUnrealUnitsPerMetre)
              .isApprox(model_forward, 1e-5f));
    // Up stays up.
    CHECK(point_from_openxr(xr.rotation * Eigen::Vector3f::UnitY()).isApprox(p.rotation * Eigen::Vector3f::UnitY(), 1e-5f));
    CHECK((point_from_unreal(ue.rotation * Eigen::Vector3f::UnitZ()) * kUnrealUnitsPerMetre)
              .isApprox(p.rotation * Eigen::Vector3f::UnitY(), 1e-5f));
  }
  // Fixed points: OpenXR's forward (-z) is the model's +z; Unreal's 100 cm forward is 1 m along +z.
  CHECK(point_from_openxr(Eigen::Vector3f(0, 0, -1)).isApprox(Eigen::Vector3f(0, 0, 1)));
  CHECK(point_from_unreal(Eigen::Vector3f(100, 0, 0)).isApprox(Eigen::Vector3f(0, 0, 1)));
  CHECK(point_from_unreal(Eigen::Vector3f(0, 100, 0)).isApprox(Eigen::Vector3f(1, 0, 0)));
  CHECK(point_from_unreal(Eigen::Vector3f(0, 0, 100)).isApprox(Eigen::Vector3f(0, 1, 0)));
}

TEST_CASE("sagittal mirror is an involution that keeps rotations proper", "[features]") {
  std::mt19937 rng(13);
  const Eigen::Matrix3f r = random_rotation(rng);
  const Eigen::Matrix3f m = mirror_sagittal(r);
  CHECK(m.determinant() == Approx(1.0f));
  CHECK(mirror_sagittal(m).isApprox(r));
  const Eigen::Vector3f v(0.3f, 0.2f, 0.1f);
  // Mirroring commutes with rotating: M (R v) = (M R M) (M v).
  CHECK(mirror_sagittal(Eigen::Vector3f(r * v)).isApprox(m * mirror_sagittal(v)));
  // A pose mirrored gives angle features with the horizontal signs flipped.
  const Eigen::Vector3f head(0, 0, 0), f(0.2f, 0.1f, 1), tip(0.3f, -0.2f, 0.5f), target(0.8f, 0.3f, 1.2f);
  const AngleFeatures a = angle_features(head, f, tip, target);
  const AngleFeatures b = angle_features(head, mirror_sagittal(f), mirror_sagittal(tip), mirror_sagittal(target));
  for (int k : {0, 2, 4}) CHECK(b(k) == Approx(-a(k)));
  for (int k : {1, 3, 5, 7, 9, 11}) CHECK(b(k) == Approx(a(k)));
  for (int k : {6, 8, 10}) CHECK(b(k) == Approx(kPi - a(k)));
}

TEST_CASE("scale and the automatic action", "[features]") {
  CHECK(scale_from_height(1.61f) == Approx(0.9471f).margin(1e-4));
  CHECK(network_scale(DeicticAction::pointing, 1.1f) == 1.0f);
  CHECK(network_scale(DeicticAction::touching, 1.1f) == 1.1f);
  CHECK(action_for_target_distance(0.79f, 1.0f) == DeicticAction::touching);
  CHECK(action_for_target_distance(0.81f, 1.0f) == DeicticAction::pointing);
  CHECK(action_for_target_distance(0.85f, 1.1f) == DeicticAction::touching);
}
