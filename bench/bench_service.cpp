// deixisd's per-frame work, piece by piece (bench/README.md, "## Service"):
// sealing and opening one motion datagram, encoding and decoding the motion
// packet, one sender frame (the Avatar pipeline into one remote room), and one
// playback sample at the receiver.
#include <benchmark/benchmark.h>

#include <vector>

#include "cli/session_csv.hpp"
#include "service/daemon/avatar_driver.hpp"
#include "service/daemon/remote_avatar.hpp"
#include "service/link/packets.hpp"
#include "service/link/seal.hpp"
#include "weights/default_model.hpp"

using namespace deixis;
using namespace deixis::service;

namespace {

AvatarFrame frame_with_joints() {
  AvatarFrame f;
  f.joint_count = 17;
  f.head_world.position = {0.1f, 1.6f, 0.2f};
  f.tip_world = {0.3f, 1.2f, 0.5f};
  return f;
}

void BM_SealOpenMotionDatagram(benchmark::State& state) {
  crypto_ready();
  std::uint8_t psk[32] = {1};
  const LinkKey key = derive_link_key(psk);
  std::uint8_t packet[1024], sealed[1500], plain[1500];
  const std::size_t n = encode_motion(frame_with_joints(), 1, 1, packet, sizeof packet);
  DatagramHeader h;
  h.sender_site = 1;
  h.receiver_site = 2;
  h.epoch = 1;
  for (auto _ : state) {
    ++h.sequence;
    const std::size_t s = seal_datagram(key, h, packet, n, sealed, sizeof sealed);
    DatagramHeader g;
    std::size_t m = 0;
    benchmark::DoNotOptimize(open_datagram(key, sealed, s, g, plain, sizeof plain, m));
  }
}
BENCHMARK(BM_SealOpenMotionDatagram);

void BM_EncodeDecodeMotion(benchmark::State& state) {
  const AvatarFrame f = frame_with_joints();
  std::uint8_t packet[1024];
  AvatarFrame g;
  for (auto _ : state) {
    const std::size_t n = encode_motion(f, 1, 1, packet, sizeof packet);
    benchmark::DoNotOptimize(decode_motion(packet, n, g));
  }
}
BENCHMARK(BM_EncodeDecodeMotion);

void BM_SenderFrame(benchmark::State& state) {
  std::vector<cli::SessionFrame> frames;
  std::string error;
  if (!cli::read_session_csv(DEIXIS_DEMO_SESSION, frames, error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  AvatarDriverSetup setup;
  setup.model = weights::load_default_model().model;
  setup.retarget.user_root_world = calibrate_root(frames[0].user.head_position, frames[0].user.head_rotation);
  AvatarDriver driver;
  if (!driver.configure(setup)) {
    state.SkipWithError("configure");
    return;
  }
  AvatarFrame out;
  std::size_t k = 0;
  for (auto _ : state) {
    const cli::SessionFrame& f = frames[k % frames.size()];
    const double t = double(k++) / 30.0;  // the session again and again, time going on
    benchmark::DoNotOptimize(driver.step(t, f.user, f.user_target_world, f.avatar_target_world, out));
  }
}
BENCHMARK(BM_SenderFrame);

void BM_PlaybackSample(benchmark::State& state) {
  RemoteAvatar r;
  AvatarFrame f = frame_with_joints();
  for (int k = 0; k < 32; ++k) {
    f.sample_time_s = k / 30.0;
    r.push(f, k / 30.0 + 0.001);
  }
  AvatarFrame out;
  double t = 0.5;
  for (auto _ : state) {
    t = t > 1.0 ? 0.5 : t + 0.001;
    benchmark::DoNotOptimize(r.sample(t, out));
  }
}
BENCHMARK(BM_PlaybackSample);

}  // namespace

BENCHMARK_MAIN();
