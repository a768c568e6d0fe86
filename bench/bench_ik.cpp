// IK benchmarks: one solve of each solver on the default skeleton.
//  BM_IkSolve<FABRIK|CCD>/warm: a pointing sweep (the fingertip on an arc in front
//    of the avatar, 1.5 mm steps, hand and head turned to it), each frame warm-
//    started from the previous one, as in a live session.
//  BM_IkSolve<FABRIK|CCD>/cold: natural reachable poses (test support), each solved
//    from the rest pose (deterministic mode).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "ik/default_skeleton.hpp"
#include "ik/effectors.hpp"
#include "ik/solver.hpp"
#include "../tests/ik/ik_test_support.hpp"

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
    e.tip_position_root = shoulder + 0.45f * dir;
    Eigen::Quaternionf hand;
    rotation_from_6d(Eigen::Vector3f(-dir.z(), 0.0f, dir.x()), Eigen::Vector3f::UnitY(), hand);
    e.hand_rotation_root =
        (Eigen::Quaternionf::FromTwoVectors(hand * Eigen::Vector3f::UnitX(), dir) * hand).normalized();
    e.hand_position_root = e.tip_position_root - e.hand_rotation_root * Eigen::Vector3f(0.17f, -0.02f, 0.01f);
    rotation_from_6d(Eigen::Vector3f(dir.x() * 0.5f, -0.1f, 1.0f), Eigen::Vector3f::UnitY(), e.head_rotation_root);
    e.head_position_root = Eigen::Vector3f(0.0f, -0.01f, 0.01f);
    out.push_back(e);
  }
  return out;
}

std::vector<Effectors> natural_targets(const Skeleton& s) {
  std::mt19937 rng(5);
  std::vector<Effectors> out;
  for (int i = 0; i < 256; ++i) out.push_back(test::effectors_of(s, test::natural_pose(s, rng)));
  return out;
}

void solve_loop(benchmark::State& state, Algorithm alg, bool warm) {
  const Skeleton s = default_skeleton();
  const std::vector<Effectors> targets = warm ? pointing_sweep() : natural_targets(s);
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
  long iterations = 0, solves = 0;
  for (auto _ : state) {
    job.effectors = targets[i];
    const bool ok = job.Run();
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(pose.position_world[static_cast<size_t>(s.tip)]);
    iterations += residual.iterations;
    ++solves;
    i = i + 1 == targets.size() ? 0 : i + 1;
  }
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves ? solves : 1);
}

void BM_IkSolveFABRIK_warm(benchmark::State& state) { solve_loop(state, Algorithm::fabrik, true); }
void BM_IkSolveCCD_warm(benchmark::State& state) { solve_loop(state, Algorithm::ccd, true); }
void BM_IkSolveFABRIK_cold(benchmark::State& state) { solve_loop(state, Algorithm::fabrik, false); }
void BM_IkSolveCCD_cold(benchmark::State& state) { solve_loop(state, Algorithm::ccd, false); }

}  // namespace

BENCHMARK(BM_IkSolveFABRIK_warm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkSolveCCD_warm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkSolveFABRIK_cold)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IkSolveCCD_cold)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
