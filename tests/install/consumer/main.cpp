// Includes the installed headers by their package paths and runs a frame.
#include <cstdio>

#include <deixis/engine/retargeter.hpp>
#include <deixis/features/convention.hpp>
#include <deixis/weights/load.hpp>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const auto loaded = deixis::weights::load_weights_file(argv[1]);
  if (!loaded) {
    std::fprintf(stderr, "%s\n", loaded.error.c_str());
    return 1;
  }
  deixis::Retargeter avatar(loaded.model, deixis::RetargeterConfig{});
  deixis::TrackingSample_world s;
  s.fingertip_position = Eigen::Vector3f(0.2f, -0.5f, 0.4f);
  if (avatar.step(s, Eigen::Vector3f(0.5f, 0.0f, 1.5f), Eigen::Vector3f(-0.5f, 0.0f, 1.5f)) != deixis::StepStatus::ok)
    return 1;
  std::printf("%.6f\n", static_cast<double>(avatar.effectors().fingertip_position_world.x()));
  return avatar.effectors().y.allFinite() ? 0 : 1;
}
