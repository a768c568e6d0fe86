// `deixis retarget` with the official right-handed checkpoint, exported by
// weights/export.py at test time: at the completion states the avatar's
// eye-to-fingertip ray meets its own target (pointing), and its fingertip
// reaches the target (touching), within a few degrees / centimetres.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>

#include "cli_run.hpp"
#include "support/session_csv_writer.hpp"

extern const char* const deixis_required_shared_path;
const char* const deixis_required_shared_path = "official/ismar2023-right.pt";

using namespace deixis;
using namespace deixis::testing;

namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;

std::string exported_weights(const std::string& hand = "right") {
  const std::string p = std::string(DEIXIS_BINARY_DIR) + "/tests/cli-official-" + hand + ".bin";
  const std::string cmd = std::string("\"") + DEIXIS_PYTHON + "\" \"" + DEIXIS_SOURCE_DIR + "/weights/export.py\" \"" +
                          DEIXIS_SHARED_DIR + "/official/ismar2023-" + hand + ".pt\" --handedness " + hand +
                          " --bin \"" + p + "\"";
  static std::string done_right, done_left;
  std::string& done = hand == "right" ? done_right : done_left;
  if (done.empty()) {
    REQUIRE(std::system(cmd.c_str()) == 0);
    done = p;
  }
  return p;
}

struct Errors {
  double mean_angle = 0, max_angle = 0, mean_he = 0, mean_ve = 0, mean_distance = 0, max_distance = 0;
  double ik_tip_gap_p90 = 0;  ///< 90th percentile of |IK fingertip - network fingertip|, metres
  int n = 0;
};

// Runs a session through the CLI and measures the avatar at each completion state.
// `left`: the user performs with the left hand, through `model` ("right":
// mirrored through the right-handed model; "left": the left-handed model as is).
Errors measure(const std::vector<DeicticAct>& acts, float user_height, const RootFrame& avatar_root,
               const std::string& tag, bool left = false, const std::string& model = "right") {
  RootFrame user_root;
  user_root.origin_world = Eigen::Vector3f(-1.0f, 1.6f * user_height / 1.7f, 3.0f);
  user_root.yaw = -0.6f;
  auto frames = synthetic_session(acts, user_root, avatar_root, user_height / 1.7f);
  if (left) frames = mirrored_session(frames, user_root, avatar_root);
  const std::string in = std::string(DEIXIS_BINARY_DIR) + "/tests/cli-official-" + tag + ".csv";
  write_session_csv(in, frames);
  char args[64];
  std::snprintf(args, sizeof args, "--user-height %.3f --avatar-root %.3f,%.3f,%.3f,%.3f", user_height,
                avatar_root.origin_world.x(), avatar_root.origin_world.y(), avatar_root.origin_world.z(),
                avatar_root.yaw * kDeg);
  const CliResult r = run_deixis("retarget --weights \"" + exported_weights(model) + "\" " + args +
                                     (left ? " --handedness left" : "") + " --out \"" + in +
                                     ".out\" \"" + in + "\"",
                                 tag);
  INFO(r.err);
  REQUIRE(r.status == 0);
  auto out = read_numeric_csv(in + ".out");
  REQUIRE(out["frame"].size() == frames.size());
  Errors e;
  // The IK skeleton meets the network's fingertip (reachable effectors).
  std::vector<double> ik_gap;
  for (std::size_t k = 0; k < frames.size(); ++k)
    ik_gap.push_back(std::hypot(out["ik_tip_px"][k] - out["tip_px"][k], out["ik_tip_py"][k] - out["tip_py"][k],
                                out["ik_tip_pz"][k] - out["tip_pz"][k]));
  std::sort(ik_gap.begin(), ik_gap.end());
  e.ik_tip_gap_p90 = ik_gap[ik_gap.size() * 9 / 10];
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (!frames[k].completion_state) continue;
    const Eigen::Vector3f head(static_cast<float>(out["head_px"][k]), static_cast<float>(out["head_py"][k]), static_cast<float>(out["head_pz"][k]));
    const Eigen::Vector3f tip(static_cast<float>(out["tip_px"][k]), static_cast<float>(out["tip_py"][k]), static_cast<float>(out["tip_pz"][k]));
    const Eigen::Vector3f target = frames[k].avatar_target_world;
    // In the avatar's root frame, as the paper measures (section 5.1.1).
    const Eigen::Vector3f ray = avatar_root.rotation_world().transpose() * (tip - head);
    const Eigen::Vector3f want = avatar_root.rotation_world().transpose() * (target - head);
    const double angle = std::acos(std::clamp(double(ray.normalized().dot(want.normalized())), -1.0, 1.0)) * kDeg;
    const double he = std::abs(std::atan2(ray.x(), ray.z()) - std::atan2(want.x(), want.z())) * kDeg;
    const double ve = std::abs(std::atan2(ray.y(), ray.z()) - std::atan2(want.y(), want.z())) * kDeg;
    const double distance = (tip - target).norm();
    e.mean_angle += angle;
    e.mean_he += he;
    e.mean_ve += ve;
    e.max_angle = std::max(e.max_angle, angle);
    e.mean_distance += distance;
    e.max_distance = std::max(e.max_distance, distance);
    ++e.n;
  }
  REQUIRE(e.n == static_cast<int>(acts.size()));
  e.mean_angle /= e.n;
  e.mean_he /= e.n;
  e.mean_ve /= e.n;
  e.mean_distance /= e.n;
  return e;
}

std::vector<DeicticAct> grid(bool touching) {
  std::vector<DeicticAct> acts;
  const double az[] = {-70, -35, 0, 35, 70};
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 3; ++j) {
      DeicticAct a;
      a.touching = touching;
      if (touching) {
        a.user_target_root = cylinder_target(az[i], -0.3 * j, 0.45);
        a.avatar_target_root = cylinder_target(az[4 - i] * 0.8, -0.3 * (2 - j), 0.4 + 0.05 * (i % 2));
      } else {
        a.user_target_root = cylinder_target(az[i], -0.5 + 0.5 * j, 1.5);
        a.avatar_target_root = cylinder_target(az[4 - i] * 0.8, 0.5 - 0.5 * j, 2.0);
      }
      acts.push_back(a);
    }
  return acts;
}
}  // namespace

TEST_CASE("pointing: the avatar's eye-fingertip ray meets its own target", "[cli][official]") {
  RootFrame avatar;
  avatar.origin_world = Eigen::Vector3f(2.0f, 1.55f, -1.0f);
  avatar.yaw = 1.2f;
  for (float height : {1.61f, 1.70f, 1.79f}) {
    const Errors e = measure(grid(false), height, avatar, "point-" + std::to_string(int(height * 100)));
    WARN("pointing, " << height << " m: mean " << e.mean_angle << " deg (HE " << e.mean_he << ", VE " << e.mean_ve
                      << "), worst " << e.max_angle << " deg over " << e.n << " completion states");
    CHECK(e.mean_angle < 5.0);
    CHECK(e.max_angle < 10.0);
    CHECK(e.ik_tip_gap_p90 < 0.01);
  }
}

TEST_CASE("touching: the avatar's fingertip reaches its own target", "[cli][official]") {
  RootFrame avatar;
  avatar.origin_world = Eigen::Vector3f(-0.5f, 1.6f, 0.5f);
  avatar.yaw = -2.0f;
  for (float height : {1.61f, 1.70f, 1.79f}) {
    const Errors e = measure(grid(true), height, avatar, "touch-" + std::to_string(int(height * 100)));
    WARN("touching, " << height << " m: mean " << 100 * e.mean_distance << " cm, worst " << 100 * e.max_distance
                      << " cm over " << e.n << " completion states");
    CHECK(e.mean_distance < 0.06);
    CHECK(e.max_distance < 0.10);
    CHECK(e.ik_tip_gap_p90 < 0.01);
  }
}

TEST_CASE("left-handed users: mirrored through the right-handed model, or the left-handed model as is",
          "[cli][official]") {
  RootFrame avatar;
  avatar.origin_world = Eigen::Vector3f(1.0f, 1.6f, 1.0f);
  avatar.yaw = 0.5f;
  for (const std::string model : {"right", "left"}) {
    const Errors p = measure(grid(false), 1.72f, avatar, "left-point-" + model, true, model);
    const Errors t = measure(grid(true), 1.72f, avatar, "left-touch-" + model, true, model);
    WARN("left hand through the " << model << "-handed model: pointing mean " << p.mean_angle << " deg (HE "
                                  << p.mean_he << ", VE " << p.mean_ve << "), worst " << p.max_angle
                                  << "; touching mean " << 100 * t.mean_distance << " cm, worst "
                                  << 100 * t.max_distance);
    if (model == "right") {
      // Mirroring through the right-handed model is as good as a right-handed user.
      CHECK(p.mean_angle < 5.0);
      CHECK(t.mean_distance < 0.06);
    } else {
      // The official left-handed checkpoint, used as is, is less accurate on
      // these (mirror-exact) takes: about 9 degrees. Bound it so a regression
      // (a mirrored sign, the wrong hand) still fails, at tens of degrees.
      CHECK(p.mean_angle < 12.0);
      CHECK(t.mean_distance < 0.08);
    }
  }
}
