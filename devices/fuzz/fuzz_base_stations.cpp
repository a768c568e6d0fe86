// libsurvive configuration text (the captures' .json) into base stations:
// no crash; every station returned has finite values and a unit rotation.
#include <cmath>
#include <cstdlib>
#include <string>

#include "devices/base_station.hpp"

using namespace deixis::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto r = parse_libsurvive_config(text);
  if (!r) {
    if (r.status.message().empty()) std::abort();
    return 0;
  }
  for (const BaseStation& s : r.value) {
    if (!s.station_world.position.allFinite() || std::fabs(s.station_world.rotation.norm() - 1.0) > 1e-9) std::abort();
    for (const SweepCalibration& c : s.calibration)
      if (!std::isfinite(c.phase + c.tilt + c.curve + c.gibbous_phase + c.gibbous_magnitude + c.ogee_phase + c.ogee_magnitude))
        std::abort();
  }
  return 0;
}
