// The header-only path as a game engine compiles it (-fno-exceptions
// -fno-rtti): the engine, the IK and the built-in model's binary loader,
// driven by hand for a few frames of the demo motion's shape.
#include <cstdio>

#include "engine/retargeter.hpp"
#include "ik/default_skeleton.hpp"
#include "ik/solver.hpp"
#include "weights/default_model.hpp"

#if defined(__cpp_exceptions) || defined(__GXX_RTTI)
#error "this translation unit must be compiled with -fno-exceptions -fno-rtti"
#endif

int main() {
  const deixis::weights::LoadResult loaded = deixis::weights::load_default_model();
  if (!loaded) {
    std::fprintf(stderr, "%s\n", loaded.error.c_str());
    return 1;
  }
  deixis::RetargeterConfig config;
  config.user_root_world.origin_world = Eigen::Vector3f(0.0f, 1.6f, 0.0f);
  deixis::Retargeter retargeter(loaded.model, config);
  const deixis::ik::Skeleton skeleton = deixis::ik::default_skeleton(1.70f, deixis::Hand::right);
  deixis::ik::SkeletonPose pose;
  deixis::ik::IkJob job;
  job.skeleton = &skeleton;
  job.root = config.avatar_root_world;
  job.warm_start = &pose;
  job.output = &pose;
  deixis::TrackingSample_world user;
  user.head_position = Eigen::Vector3f(0.0f, 1.6f, 0.0f);
  user.hand_position = Eigen::Vector3f(0.2f, 1.25f, 0.25f);
  for (int t = 0; t < 30; ++t) {
    user.fingertip_position = Eigen::Vector3f(0.25f, 1.2f + 0.01f * t, 0.35f + 0.01f * t);
    if (retargeter.step(user, Eigen::Vector3f(0.6f, 1.7f, 2.0f), Eigen::Vector3f(-0.6f, 1.7f, 2.0f)) !=
        deixis::StepStatus::ok)
      return 1;
    job.effectors = retargeter.effectors().root;
    if (!job.Run()) return 1;
  }
  // The solved fingertip is where the network put the avatar's (within the IK's 1 mm tolerance).
  const float miss = (pose.position_world[static_cast<std::size_t>(skeleton.tip)] -
                      retargeter.effectors().fingertip_position_world).norm();
  std::printf("header-only engine, -fno-exceptions -fno-rtti: 30 frames, IK fingertip %.2f mm from the network's\n",
              1e3 * miss);
  return miss < 0.005f ? 0 : 1;
}
