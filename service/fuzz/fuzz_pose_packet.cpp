// The udp source's pose packet on any bytes: what decodes is finite and unit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "service/daemon/pose_packet.hpp"

using namespace deixis::service;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  PoseSample s;
  if (decode_pose_packet(data, size, s)) {
    if (!s.user.head_position.allFinite() || !s.user.fingertip_position.allFinite() ||
        std::abs(s.user.head_rotation.norm() - 1.0f) > 1e-3f || std::abs(s.user.hand_rotation.norm() - 1.0f) > 1e-3f)
      std::abort();
  }
  return 0;
}
