// The IK job: the avatar's upper body from the network's end effectors.
//
//   deixis::ik::IkJob job;
//   job.skeleton = &skeleton;        // built once
//   job.effectors = effectors;       // avatar root frame
//   job.root = root;                 // avatar root in the room
//   job.warm_start = &pose;          // last frame (optional)
//   job.output = &pose;              // caller-owned
//   if (!job.Run()) { /* job.Validate(&why) names the bad field */ }
#pragma once

#include <algorithm>
#include <cmath>

#include "ccd.hpp"
#include "closure.hpp"
#include "effectors.hpp"
#include "fabrik.hpp"
#include "pose.hpp"
#include "skeleton.hpp"
#include "solver_settings.hpp"
#include "solver_work.hpp"

namespace deixis::ik {

// Inputs with safe defaults, caller-owned outputs; nothing allocates, nothing
// throws. Run() solves the finger first with the wrist pinned at the hand target
// (the wrist takes the hand rotation, the finger the rest of the way to the tip),
// moves the wrist goal by whatever the finger cannot reach, then solves the body
// for the head and wrist goals: tracking from the warm start, the selected
// algorithm where tracking does not converge, closure at the end.
struct IkJob {
  const Skeleton* skeleton = nullptr;        // not owned; built (valid) skeleton
  Effectors effectors;                       // targets in the avatar's root frame
  RootFrame root;                            // the avatar's root in its room
  SolverSettings settings;
  const SkeletonPose* warm_start = nullptr;  // optional: previous result (may be `output`)
  SkeletonPose* output = nullptr;            // required: local rotations, world transforms
  IkResidual* residual = nullptr;            // optional

  // Checks every field. On failure, `why` (if given) points to a static message
  // naming the field.
  bool Validate(const char** why = nullptr) const {
    auto bad = [&](const char* what) {
      if (why) *why = what;
      return false;
    };
    auto position_ok = [](const Eigen::Vector3f& p) { return p.allFinite() && p.norm() < 1000.0f; };
    if (!skeleton) return bad("skeleton is null");
    if (!skeleton->valid) return bad("skeleton is not built (use build_skeleton or default_skeleton)");
    if (!output) return bad("output is null");
    const Effectors& e = effectors;
    if (!position_ok(e.head_position_root)) return bad("effectors.head_position_root is not finite (or beyond 1 km)");
    if (!position_ok(e.hand_position_root)) return bad("effectors.hand_position_root is not finite (or beyond 1 km)");
    if (!position_ok(e.fingertip_position_root)) return bad("effectors.fingertip_position_root is not finite (or beyond 1 km)");
    if (!is_unit_quaternion(e.head_rotation_root)) return bad("effectors.head_rotation_root is not a unit quaternion");
    if (!is_unit_quaternion(e.hand_rotation_root)) return bad("effectors.hand_rotation_root is not a unit quaternion");
    if (!position_ok(root.origin_world)) return bad("root.origin_world is not finite (or beyond 1 km)");
    if (!std::isfinite(root.yaw)) return bad("root.yaw is not finite");
    const SolverSettings& s = settings;
    if (s.algorithm != Algorithm::fabrik && s.algorithm != Algorithm::ccd) return bad("settings.algorithm is unknown");
    if (!(s.max_iterations >= 0 && s.max_iterations <= 1000))
      return bad("settings.max_iterations is outside 0..1000 (0: the algorithm's default)");
    if (!(std::isfinite(s.tolerance_m) && s.tolerance_m > 0.0f)) return bad("settings.tolerance_m must be > 0");
    if (!(std::isfinite(s.tolerance_rad) && s.tolerance_rad > 0.0f)) return bad("settings.tolerance_rad must be > 0");
    if (!(s.max_step_rad > 0.0f && s.max_step_rad <= kPi)) return bad("settings.max_step_rad is outside (0, pi]");
    if (!(std::isfinite(s.head_weight) && std::isfinite(s.hand_weight) && s.head_weight >= 0.0f &&
          s.hand_weight >= 0.0f && s.head_weight + s.hand_weight > 0.0f))
      return bad("settings.head_weight / hand_weight must be >= 0 with a positive sum");
    if (!(s.warm_max_iterations >= 0 && s.warm_max_iterations <= 1000))
      return bad("settings.warm_max_iterations is outside 0..1000");
    if (!(s.tracking_steps >= 0 && s.tracking_steps <= 1000)) return bad("settings.tracking_steps is outside 0..1000");
    if (!(s.closure_steps >= 0 && s.closure_steps <= 1000)) return bad("settings.closure_steps is outside 0..1000");
    if (!(s.cold_restarts >= 0 && s.cold_restarts <= 2)) return bad("settings.cold_restarts is outside 0..2");
    if (!(std::isfinite(s.chest_stiffness) && s.chest_stiffness >= 0.0f))
      return bad("settings.chest_stiffness must be >= 0");
    if (!(std::isfinite(s.orientation_weight) && s.orientation_weight >= 0.0f))
      return bad("settings.orientation_weight must be >= 0");
    if (!(std::isfinite(s.orientation_lever_m) && s.orientation_lever_m > 0.0f))
      return bad("settings.orientation_lever_m must be > 0");
    if (warm_start && !s.deterministic)
      for (int j = 0; j < skeleton->joint_count; ++j)
        if (!is_unit_quaternion(warm_start->local_rotation[static_cast<size_t>(j)]))
          return bad("warm_start.local_rotation has a joint that is not a unit quaternion");
    if (why) *why = "";
    return true;
  }

  bool Run() const {
    if (!Validate()) return false;
    const Skeleton& s = *skeleton;
    detail::Work w(s, settings);
    const bool warm = warm_start && !settings.deterministic;
    const int cold_iterations = settings.max_iterations > 0                ? settings.max_iterations
                                : settings.algorithm == Algorithm::fabrik ? kFabrikIterations
                                                                          : kCcdIterations;
    const int max_iterations = warm ? std::min(cold_iterations, settings.warm_max_iterations) : cold_iterations;
    for (int j = 0; j < s.joint_count; ++j) {
      const Eigen::Quaternionf start =
          warm ? warm_start->local_rotation[static_cast<size_t>(j)].normalized() : Eigen::Quaternionf::Identity();
      w.local[j] = clamp_to_limits(start, s.limits[j]);
    }
    w.reset_leaves();

    detail::JointTargets t;
    t.head_position = effectors.head_position_root;
    t.head_rotation = (effectors.head_rotation_root * s.head_frame_in_joint.conjugate()).normalized();
    t.hand_position = effectors.hand_position_root;
    t.wrist_rotation = (effectors.hand_rotation_root * s.hand_frame_in_joint.conjugate()).normalized();
    t.tip_position = effectors.fingertip_position_root;

    // Finger, wrist pinned at the hand target.
    const Chain& f = s.finger;
    w.rot[s.wrist] = t.wrist_rotation;
    w.pos[s.wrist] = t.hand_position;
    w.chain_fk(f, 1);
    const float finger_tolerance = 0.25f * settings.tolerance_m;
    if (warm) detail::finger_closure_steps(w, t.tip_position, finger_tolerance, settings.tracking_steps);
    float finger_error = (w.pos[s.tip] - t.tip_position).norm();
    for (int it = 0; it < max_iterations && finger_error > finger_tolerance; ++it) {
      w.begin_iteration();
      if (settings.algorithm == Algorithm::fabrik)
        detail::fabrik_finger_iteration(w, t.tip_position);
      else
        detail::ccd_finger_iteration(w, t.tip_position);
      const float e = (w.pos[s.tip] - t.tip_position).norm();
      if (finger_error - e < 1e-6f) break;  // out of reach or at a limit: no more to gain
      finger_error = e;
    }
    if (finger_error > finger_tolerance)
      detail::finger_closure_steps(w, t.tip_position, finger_tolerance, settings.closure_steps);
    t.wrist_position = t.hand_position + (t.tip_position - w.pos[s.tip]);

    // Body. A warm start is tracked first: a few least-squares steps from the
    // previous pose (closure.hpp) follow targets that moved a little with the
    // smallest joint motion. Where that does not converge (a cold start, a jump
    // of the targets, a limit in the way), the selected algorithm finds the
    // posture from there, keeping the best pose seen, and the closure finishes.
    w.fk();
    const int tracking = warm ? detail::closure_steps(w, t, settings.tracking_steps, true) : 0;
    bool converged = false, ignored_converged = false;
    detail::cost(w, t, converged);
    int iterations = 0, closure = 0;
    if (!converged) converged = detail::solve_body(w, t, max_iterations, warm, iterations, closure);
    // Fresh starts, where a solve can settle in a local minimum (the arm twisted
    // the wrong way round, so that the hand's rotation cannot be met): a cold
    // start runs again from the upper arm turned a quarter turn either way about
    // its bone. A warm start whose result still misses by more than a centimetre
    // (it followed a target that jumped into another basin) tries the rest pose
    // and those two seeds as well; a pose that already missed after such a try
    // (targets out of reach) does not try again, so that time stays bounded.
    const bool fresh_starts =
        !converged && (!warm || (detail::cost(w, t, ignored_converged) > detail::kFallbackCost &&
                                 !warm_start->unmet_after_fresh_starts));
    if (fresh_starts) {
      Eigen::Quaternionf best_local[kMaxJoints];
      for (int j = 0; j < s.joint_count; ++j) best_local[j] = w.local[j];
      float best = detail::cost(w, t, ignored_converged);
      const int upper = detail::widest_twist_joint(s, s.arm_branch);
      const int first_seed = warm ? -1 : 0;  // -1: the rest pose itself
      const int seeds = std::min(settings.cold_restarts, detail::kColdRestartSeeds);
      for (int k = first_seed; k < seeds && !converged; ++k) {
        for (int j = 0; j < s.joint_count; ++j)
          if (!s.is_leaf(j) && !detail::in_chain(s.finger, j))
            w.local[j] = clamp_to_limits(Eigen::Quaternionf::Identity(), s.limits[j]);
        if (k >= 0) detail::seed_upper_arm(w, upper, k);
        w.fk();
        int it = 0, cl = 0;
        const bool ok = detail::solve_body(w, t, cold_iterations, false, it, cl);
        iterations += it;
        closure += cl;
        const float c = detail::cost(w, t, ignored_converged);
        if (c < best) {
          best = c;
          converged = ok;
          for (int j = 0; j < s.joint_count; ++j) best_local[j] = w.local[j];
        }
      }
      for (int j = 0; j < s.joint_count; ++j) w.local[j] = best_local[j];
      w.fk();
    }

    SkeletonPose& out = *output;
    out.unmet_after_fresh_starts = !converged && (fresh_starts || (warm && warm_start->unmet_after_fresh_starts));
    for (int j = 0; j < s.joint_count; ++j) out.local_rotation[static_cast<size_t>(j)] = w.local[j];
    forward_kinematics(s, root, out);
    if (residual) {
      *residual = detail::measure(w, t);
      residual->iterations = iterations;
      residual->tracking_steps = tracking;
      residual->closure_steps = closure;
      bool ok = false;
      detail::cost(w, t, ok);
      residual->converged = ok;
    }
    return true;
  }
};

// Effectors given in the room, brought into the avatar's root frame.
inline Effectors effectors_world_to_root(const Effectors& world, const RootFrame& root) {
  Effectors r;
  const Eigen::Quaternionf inv = root.orientation_world().conjugate();
  r.head_position_root = root.point_to_root(world.head_position_root);
  r.hand_position_root = root.point_to_root(world.hand_position_root);
  r.fingertip_position_root = root.point_to_root(world.fingertip_position_root);
  r.head_rotation_root = (inv * world.head_rotation_root).normalized();
  r.hand_rotation_root = (inv * world.hand_rotation_root).normalized();
  return r;
}

}  // namespace deixis::ik
