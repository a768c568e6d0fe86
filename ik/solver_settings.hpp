// Settings and residual of one IK solve.
#pragma once

#include "rotation_math.hpp"

namespace deixis::ik {

enum class Algorithm { fabrik, ccd };

constexpr int kFabrikIterations = 24;
constexpr int kCcdIterations = 64;

struct SolverSettings {
  Algorithm algorithm = Algorithm::fabrik;
  // Body iterations per solve (the finger gets as many); 0 picks the algorithm's
  // default: kFabrikIterations or kCcdIterations (CCD converges more slowly).
  int max_iterations = 0;
  // With a warm start, the algorithm runs only where tracking stalls, and then
  // for at most this many iterations: a frame whose targets are out of reach
  // (which tracking cannot meet either) stays within a bounded time.
  int warm_max_iterations = 8;
  // Damped least-squares steps on all body joints at once (ik/closure.hpp).
  // Tracking: from the warm start, before the algorithm, which then runs only if
  // they leave the targets unmet. Closure: after the algorithm, when its
  // iterations leave the targets unmet. 0: none.
  int tracking_steps = 16;
  int closure_steps = 16;
  // Fresh starts for a solve that does not converge: a cold start (no warm
  // start, or deterministic) runs again from this many seeds (the upper arm
  // turned +-90 degrees about its bone); a warm frame still over 1 cm off tries
  // the rest pose and as many seeds. 0..2.
  int cold_restarts = 2;
  float tolerance_m = 2e-4f;             // stop when every effector is this close...
  float tolerance_rad = deg_to_rad(0.2f);  // ...and head and hand rotations this close
  float max_step_rad = deg_to_rad(25.0f);  // largest change of one joint in one iteration
  // How hard each branch pulls the shared spine (the sub-base and the joints below
  // it). The arm reaches far on its own, so the head leads.
  float head_weight = 1.0f;
  float hand_weight = 0.3f;
  float chest_stiffness = 0.03f;         // FABRIK: pull of the sub-base towards its parent's axes
  float orientation_weight = 0.5f;       // CCD: weight of the rotation points of an effector
  float orientation_lever_m = 0.1f;      // CCD: distance of those points from the effector
  // Start every solve from the rest pose, ignoring IkJob::warm_start, so that a
  // frame's result depends on that frame's inputs only (tests, reproducible runs).
  bool deterministic = false;
};

// How far the solved pose is from the targets (root frame, metres / radians).
struct IkResidual {
  float tip_m = 0.0f;             // fingertip to its target
  float head_position_m = 0.0f;
  float hand_position_m = 0.0f;   // wrist to the hand target
  float head_rotation_rad = 0.0f;
  float hand_rotation_rad = 0.0f;
  int iterations = 0;             // body iterations run
  int tracking_steps = 0;         // tracking steps run before them (warm start)
  int closure_steps = 0;          // closure steps run after them
  bool converged = false;         // every term within tolerance
};

}  // namespace deixis::ik
