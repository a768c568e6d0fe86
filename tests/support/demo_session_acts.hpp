#pragma once
// The deictic acts of examples/demo-session.csv: a 1.70 m user points at three
// targets and touches two, each with a different counterpart in the avatar's
// room (azimuth degrees, height and distance in metres, root frames). Shared by
// make_demo_session (which writes the file) and the IK benchmark (which retargets
// the same session).
#include <vector>

#include "synthetic_session.hpp"

namespace deixis::testing {

inline std::vector<DeicticAct> demo_session_acts() {
  return {
      {cylinder_target(-35, 0.0, 1.5), cylinder_target(30, 0.3, 2.5), false},
      {cylinder_target(35, 0.5, 1.5), cylinder_target(-50, 0.0, 1.8), false},
      {cylinder_target(0, -0.5, 1.5), cylinder_target(60, -0.4, 1.5), false},
      {cylinder_target(35, -0.3, 0.45), cylinder_target(-20, -0.6, 0.4), true},
      {cylinder_target(-35, -0.6, 0.4), cylinder_target(35, 0.0, 0.45), true},
  };
}

}  // namespace deixis::testing
