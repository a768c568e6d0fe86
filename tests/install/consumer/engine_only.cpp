// The engine alone, installed: <prefix>/include/deixis on the include path,
// Eigen the only dependency, no exceptions, no RTTI.
#include <cstdio>

#include "engine/retargeter.hpp"
#include "weights/default_model.hpp"

int main() {
  const deixis::weights::LoadResult loaded = deixis::weights::load_default_model();
  if (!loaded) return 1;
  deixis::Retargeter avatar(loaded.model, deixis::RetargeterConfig{});
  deixis::TrackingSample_world s;
  s.fingertip_position = Eigen::Vector3f(0.2f, -0.5f, 0.4f);
  if (avatar.step(s, Eigen::Vector3f(0.5f, 0.0f, 1.5f), Eigen::Vector3f(-0.5f, 0.0f, 1.5f)) != deixis::StepStatus::ok)
    return 1;
  std::printf("engine only: fingertip x %.4f\n", static_cast<double>(avatar.effectors().fingertip_position_world.x()));
  return avatar.effectors().y.allFinite() ? 0 : 1;
}
