// IK benchmarks: one solve of each solver on the default skeleton.
//  BM_IkSolve<FABRIK|CCD>/session: the built-in model's end effectors on the demo
//    session (examples/demo-session.csv's acts: three pointings, two touches,
//    570 frames), each frame warm-started from the previous one: the workload of
//    `deixis retarget`. Includes the target switches, where the network's hand
//    moves up to 20 cm in a frame.
//  BM_IkSolve<FABRIK|CCD>/natural: a motion through natural reachable poses (test
//    support; 30 frames from one pose to the next), warm-started.
//  BM_IkSolve<FABRIK|CCD>/sweep: a pointing sweep (the fingertip on an arc in
//    front of the avatar, 1.5 mm steps, hand and head turned to it), warm-started.
//  BM_IkSolve<FABRIK|CCD>/cold: natural reachable poses, each solved from the rest
//    pose (deterministic mode): the first frame of a session.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "engine/network_output.hpp"
#include "engine/retargeter.hpp"
#include "ik/default_skeleton.hpp"
#include "ik/effectors.hpp"
#include "ik/solver.hpp"
#include "weights/default_model.hpp"
#include "../tests/ik/ik_test_support.hpp"
#include "../tests/support/demo_session_acts.hpp"

using namespace deixis::ik;

namespace {

std::vector<Effectors> pointing_sweep() {
  std::vector<Effectors> out;
  const Eigen::Vector3f shoulder(0.18f, -0.19f, -0.10f);
  for (int step = 0; step < 1200; ++step) {
    const int k = step < 600 ? step : 1199 - step;  // there and back: no jump at wrap-around
    const float r = deg_to_rad(-60.0f + 0.2f * static_cast<float>(k));
    const Eigen::Vector3f dir = Eigen::Vector3f(std::sin(r), -0.2f, std::cos(r)).normalized();
    Effectors e;
    e.fingertip_position_root = shoulder + 0.45f * dir;
    Eigen::Quaternionf hand = Eigen::Quaternionf::Identity();  // rotation_from_6d leaves it unset on a degenerate frame
    rotation_from_6d(Eigen::Vector3f(-dir.z(), 0.0f, dir.x()), Eigen::Vector3f::UnitY(), hand);
    e.hand_rotation_root =
        (deixis::ik::rotation_between(hand * Eigen::Vector3f::UnitX(), dir) * hand).normalized();
    e.hand_position_root = e.fingertip_position_root - e.hand_rotation_root * Eigen::Vector3f(0.17f, -0.02f, 0.01f);
    rotation_from_6d(Eigen::Vector3f(dir.x() * 0.5f, -0.1f, 1.0f), Eigen::Vector3f::UnitY(), e.head_rotation_root);
    e.head_position_root = Eigen::Vector3f(0.0f, -0.01f, 0.01f);
    out.push_back(e);
  }
  return out;
}

std::vector<Effectors> session_targets() {
  const deixis::weights::LoadResult model = deixis::weights::load_default_model();
  if (!model) {
    std::fprintf(stderr, "bench_ik: %s\n", model.error.c_str());
    std::exit(2);
  }
  deixis::RetargeterConfig config;
  config.user_root_world.origin_world = Eigen::Vector3f(0.0f, 1.6f, 0.0f);
  const std::vector<deixis::testing::SyntheticFrame> frames = deixis::testing::synthetic_session(
      deixis::testing::demo_session_acts(), config.user_root_world, config.avatar_root_world, 1.0f);
  deixis::Retargeter retargeter(model.model, config);
  std::vector<Effectors> out;
  for (const auto& f : frames) {
    retargeter.step(f.user, f.user_target_world, f.avatar_target_world);
    Effectors e;
    if (decode_end_effectors(retargeter.effectors().y.data(), e) != deixis::DecodeStatus::ok) {
      std::fprintf(stderr, "bench_ik: degenerate network output\n");
      std::exit(2);
    }
    out.push_back(e);
  }
  return out;
}

std::vector<Effectors> natural_motion(const Skeleton& s) {
  std::vector<Effectors> out;
  for (const SkeletonPose& p : test::natural_motion(s, 100, 40)) out.push_back(test::effectors_of(s, p));
  return out;
}

std::vector<Effectors> natural_targets(const Skeleton& s) {
  std::mt19937 rng(5);
  std::vector<Effectors> out;
  for (int i = 0; i < 256; ++i) out.push_back(test::effectors_of(s, test::natural_pose(s, rng)));
  return out;
}

enum class Workload { session, natural, sweep, cold };

void solve_loop(benchmark::State& state, Algorithm alg, Workload load) {
  const Skeleton s = default_skeleton();
  const bool warm = load != Workload::cold;
  const std::vector<Effectors> targets = load == Workload::session   ? session_targets()
                                         : load == Workload::natural ? natural_motion(s)
                                         : load == Workload::sweep   ? pointing_sweep()
                                                                     : natural_targets(s);
  SkeletonPose pose;
  IkResidual residual;
  IkJob job;
  job.skeleton = &s;
  job.settings.algorithm = alg;
  job.settings.deterministic = !warm;
  job.warm_start = &pose;
  job.output = &pose;
  job.residual = &residual;
  // Settle on the first target so that the timed frames are steady-state ones.
  job.effectors = targets[0];
  for (int i = 0; i < 20; ++i) job.Run();
  size_t i = 0;
  long iterations = 0, tracking = 0, solves = 0, converged = 0;
  for (auto _ : state) {
    job.effectors = targets[i];
    const bool ok = job.Run();
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(pose.position_world[static_cast<size_t>(s.tip)]);
    iterations += residual.iterations;
    tracking += residual.tracking_steps;
    converged += residual.converged ? 1 : 0;
    ++solves;
    i = i + 1 == targets.size() ? 0 : i + 1;
  }
  const double n = static_cast<double>(solves ? solves : 1);
  state.counters["iterations"] = static_cast<double>(iterations) / n;
  state.counters["tracking"] = static_cast<double>(tracking) / n;
  state.counters["converged"] = static_cast<double>(converged) / n;
}

void BM_IkSolveFABRIK_session(benchmark::State& state) { solve_loop(state, Algorithm::fabrik, Workload::session); }
void BM_IkSolveCCD_session(benchmark::State& state) { solve_loop(state, Algorithm::ccd, Workload::session); }
void BM_IkSolveFABRIK_natural(benchmark::State& state) { solve_loop(state, Algorithm::fabrik, Workload::natural); }
void BM_IkSolveCCD_natural(benchmark::State& state) { solve_loop(state, Algorithm::ccd, Workload::natural); }
void BM_IkSolveFABRIK_sweep(benchmark::State& state) { solve_loop(state, Algorithm::fabrik, Workload::sweep); }
void BM_IkSolveCCD_sweep(benchmark::State& state) { solve_loop(state, Algorithm::ccd, Workload::sweep); }
void BM_IkSolveFABRIK_cold(benchmark::State& state) { solve_loop(state, Algorithm::fabrik, Workload::cold); }
void BM_IkSolveCCD_cold(benchmark::State& state) { solve_loop(state, Algorithm::ccd, Workload::cold); }

}  // namespace

BENCHMARK(BM_IkSolveFABRIK_session)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkSolveCCD_session)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkSolveFABRIK_natural)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkSolveCCD_natural)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkSolveFABRIK_sweep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkSolveCCD_sweep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkSolveFABRIK_cold)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkSolveCCD_cold)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
