// The project's own model on the project's own demo session, retargeted by
// the aarch64 build (under the emulator) and by the host's x86-64 build:
// 570 autoregressive frames, whose float rounding differs between the two
// instruction sets (NEON fused multiply-adds, another libm), must agree.
//
// Not every setting is well-conditioned enough for that. With the avatar's
// root at yaw 45 or 90 degrees the built-in model, holding a point, falls
// into a jitter of period 2-3 frames (2 cm at the wrist) around frames 160 and
// 435; a rounding difference shifts its phase by a frame, and the outputs then
// differ by up to 0.14 for a few frames. The baseline x86-64 and x86-64-v3
// builds on one machine differ there just as much, so those settings test the
// model's stability, not the port, and are left out here.
#include "session_parity.hpp"

namespace {

using deixis::aarch64_testing::check_session_agrees;

const std::string kDemo = std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-session.csv";

}  // namespace

TEST_CASE("built-in model, demo session: the README's main job", "[aarch64][session]") {
  check_session_agrees("builtin-default", kDemo, {});
}

TEST_CASE("built-in model, demo session: a short user, a tall avatar, FABRIK", "[aarch64][session]") {
  check_session_agrees("builtin-heights", kDemo,
                       {"--user-height", "1.61", "--avatar-height", "1.85", "--ik", "fabrik"});
}

TEST_CASE("built-in model, demo session: the avatar's root moved and turned", "[aarch64][session]") {
  check_session_agrees("builtin-root", kDemo,
                       {"--user-height", "1.61", "--avatar-height", "1.85", "--avatar-root", "1,0,2,-30"});
}

TEST_CASE("built-in model, demo session: a left-handed user (the model run mirrored)", "[aarch64][session]") {
  check_session_agrees("builtin-left", kDemo, {"--handedness", "left"});
}
