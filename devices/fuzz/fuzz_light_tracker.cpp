// Any sequence of syncs, sweeps (Lighthouse 2, and Lighthouse 1 flashes and
// sweeps) and IMU samples into a LightTracker (angles, OOTX, solver, filter)
// with a synthetic device and four stations (two of each kind): no crash,
// and every pose out is finite with a unit quaternion.
#include <array>
#include <cmath>
#include <cstdlib>

#include "devices/fuzz/light_events.hpp"
#include "devices/light_tracker.hpp"
#include "tests/devices/lighthouse_synth.hpp"

using namespace deixis::devices;

namespace {
struct CheckedSink final : PoseSink {
  void on_pose(const TrackedPose& p) override {
    if (!p.head_world.position.allFinite() || !p.model_world.position.allFinite() ||
        std::fabs(p.model_world.rotation.norm() - 1.0) > 1e-6 || !std::isfinite(p.rms_rad))
      std::abort();
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Two Lighthouse 2 stations (channels 3, 11) and two Lighthouse 1 ones (modes 1, 2).
  static const auto stations = [] {
    auto s = synth::stations();
    std::array<std::array<float, 2>, 2> tilt{};
    for (const BaseStation& b : synth::lh1_stations(tilt)) s.push_back(b);
    return s;
  }();
  static const ViveConfig config = synth::tracker_config();
  CheckedSink sink;
  LightTracker tracker(config, stations, sink);
  // A seed costs ~0.5 ms (more under ASan); long inputs are cut so that runs stay fast.
  fuzz::for_each_light_event(data, size < 1024 ? size : 1024, tracker);
  return 0;
}
