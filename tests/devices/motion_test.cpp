// Orientation filter and TrackingFrame assembly on analytic motions.
#include <cmath>

#include <catch2/catch.hpp>

#include "devices/orientation_filter.hpp"
#include "devices/tracking_frame.hpp"

using namespace deixis::devices;

namespace {

ImuSample sample_at(double t, const Eigen::Vector3d& accel_imu, const Eigen::Vector3d& gyro_imu) {
  ImuSample s;
  s.time_s = t;
  s.ticks = static_cast<std::uint64_t>(t * kTicksPerSecond);
  s.accel_imu = accel_imu;
  s.gyro_imu = gyro_imu;
  return s;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

// Heading of the IMU's x axis about +y, degrees.
double yaw_deg(const Eigen::Quaterniond& world_from_imu) {
  const Eigen::Vector3d x = world_from_imu * Eigen::Vector3d::UnitX();
  return std::atan2(-x.z(), x.x()) * 180.0 / M_PI;
}

}  // namespace

TEST_CASE("Orientation: a tilted device at rest settles with gravity on +y") {
  // The device is rotated by R; at rest the accelerometer reads the specific
  // force, R^T * (0, g, 0), in its own frame.
  const Eigen::Quaterniond R(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 0.3, -0.2).normalized()));
  const Eigen::Vector3d accel = R.conjugate() * Eigen::Vector3d(0, kStandardGravity, 0);
  OrientationFilter f;
  for (int i = 0; i < 2000; ++i) REQUIRE(f.update(sample_at(i * 1e-3, accel, Eigen::Vector3d::Zero())));
  CHECK(angle_deg(f.world_from_imu() * accel, Eigen::Vector3d::UnitY()) < 0.05);
  // The filter's tilt equals R's tilt (yaw is free).
  const Eigen::Vector3d up_true = R.conjugate() * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d up_est = f.world_from_imu().conjugate() * Eigen::Vector3d::UnitY();
  CHECK(angle_deg(up_true, up_est) < 0.05);
}

TEST_CASE("Orientation: rotation about gravity integrates to the analytic yaw") {
  const double omega = 1.0;  // rad/s about the IMU's +y, which points up
  const Eigen::Vector3d accel(0, kStandardGravity, 0);
  OrientationFilter f;
  const int n = 1500;  // 1.5 s at 1 kHz
  for (int i = 0; i <= n; ++i) REQUIRE(f.update(sample_at(i * 1e-3, accel, Eigen::Vector3d(0, omega, 0))));
  // Counter-clockwise about +y seen from above turns x toward -z.
  CHECK(yaw_deg(f.world_from_imu()) == Approx(omega * n * 1e-3 * 180.0 / M_PI).margin(0.05));
}

TEST_CASE("Orientation: gyro bias is learnt at rest and stops the yaw drift") {
  const Eigen::Vector3d bias(0.01, -0.02, 0.015);
  const Eigen::Vector3d accel(0, kStandardGravity, 0);
  OrientationFilter f;
  double t = 0.0;
  for (int i = 0; i < 10000; ++i, t += 1e-3) f.update(sample_at(t, accel, bias));
  CHECK(f.at_rest());
  CHECK((f.gyro_bias() - bias).norm() < 1e-4);
  const double yaw_before = yaw_deg(f.world_from_imu());
  for (int i = 0; i < 10000; ++i, t += 1e-3) f.update(sample_at(t, accel, bias));
  // Uncorrected, 0.02 rad/s about up would turn 11.5 degrees in 10 s.
  CHECK(std::abs(yaw_deg(f.world_from_imu()) - yaw_before) < 0.05);
}

TEST_CASE("Orientation: non-finite samples are ignored") {
  OrientationFilter f;
  CHECK_FALSE(f.update(sample_at(0.0, Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::Zero())));
  CHECK_FALSE(f.initialised());
  REQUIRE(f.update(sample_at(0.0, Eigen::Vector3d(0, 9.8, 0), Eigen::Vector3d::Zero())));
  CHECK_FALSE(f.update(sample_at(0.001, Eigen::Vector3d(0, 9.8, 0), Eigen::Vector3d(0, INFINITY, 0))));
  CHECK(f.world_from_imu().coeffs().allFinite());
}

namespace {
Pose head_at(double t) {
  Pose p;
  p.position = Eigen::Vector3d(0.1 * t, 1.6, -0.5 * t);
  p.rotation = Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d::UnitY());
  return p;
}
Pose tracker_at(double t) {
  Pose p;
  p.position = Eigen::Vector3d(0.3, 1.2 + 0.2 * t, -0.2);
  p.rotation = Eigen::AngleAxisd(0.5 * t, Eigen::Vector3d::UnitX());
  return p;
}
}  // namespace

TEST_CASE("TrackingFrame: 30 fps frames interpolate the sources at their own time") {
  TrackingFrameSettings s;
  s.tracker_to_wrist.position = Eigen::Vector3d(0.0, -0.03, 0.02);
  s.tracker_to_wrist.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  TrackingFrameAssembler a(s);
  // Sources at 90 Hz (head) and 250 Hz (tracker), 1 s.
  int frames = 0;
  TrackingFrame f;
  int last_head = -1;
  for (int k = 0; k <= 250; ++k) {
    const double t = k / 250.0;
    a.push_wrist_tracker(t, tracker_at(t));
    if (static_cast<int>(t * 90.0) != last_head) {
      last_head = static_cast<int>(t * 90.0);
      a.push_head(t, head_at(t));
    }
    while (a.next_frame(t, f)) {
      CHECK(f.index == static_cast<std::uint64_t>(frames));
      CHECK(f.time_s == Approx(frames / 30.0));
      ++frames;
      REQUIRE(f.wrist_valid);
      const Pose expected_wrist = tracker_at(f.time_s) * s.tracker_to_wrist;
      CHECK((f.right_wrist_world.position - expected_wrist.position).norm() < 1e-3);
      CHECK(f.right_wrist_world.rotation.angularDistance(expected_wrist.rotation) < 1e-3);
      REQUIRE(f.head_valid);
      CHECK((f.head_world.position - head_at(f.time_s).position).norm() < 1e-9);
      CHECK(f.head_world.rotation.angularDistance(head_at(f.time_s).rotation) < 1e-9);
      // No glove: the hand model's fingertip along the wrist's f axis.
      CHECK_FALSE(f.fingertip_from_glove);
      const Eigen::Vector3d tip = expected_wrist.apply(model_index_tip_hand(s.hand));
      CHECK((f.index_tip_world - tip).norm() < 1e-3);
    }
  }
  CHECK(frames == 30);  // frames 0..29; frame 30 (t = 1 s) is due 25 ms after the last sample
}

TEST_CASE("TrackingFrame: glove fingertip through the glove-to-hand offset; stale sources are invalid") {
  TrackingFrameSettings s;
  s.glove_to_hand.position = Eigen::Vector3d(0.0, 0.01, 0.0);
  TrackingFrameAssembler a(s);
  GloveFrame g;
  g.index_tip_hand = Eigen::Vector3d(0.02, 0.0, 0.15);
  for (int k = 0; k <= 10; ++k) {
    const double t = k / 100.0;
    a.push_wrist_tracker(t, tracker_at(t));
    g.time_s = t;
    a.push_glove(g);
  }
  TrackingFrame f;
  REQUIRE(a.next_frame(0.1, f));
  REQUIRE(a.next_frame(0.1, f));
  CHECK(f.time_s == Approx(1.0 / 30.0));
  CHECK(f.fingertip_from_glove);
  const Eigen::Vector3d expected = tracker_at(f.time_s).apply(Eigen::Vector3d(0.02, 0.01, 0.15));
  CHECK((f.index_tip_world - expected).norm() < 1e-3);
  CHECK_FALSE(f.head_valid);
  REQUIRE(a.next_frame(0.1, f));  // 0.0667 s
  CHECK_FALSE(a.next_frame(0.1, f));  // the next frame (0.1 s) is due at 0.125 s
  // 0.3 s later with no new samples: beyond max_hold, nothing is valid.
  while (a.next_frame(0.43, f)) {
  }
  CHECK(f.time_s == Approx(0.4));
  CHECK_FALSE(f.wrist_valid);
}
