// One solve allocates nothing: a counting global operator new, plus Eigen's own
// run-time check (EIGEN_RUNTIME_NO_MALLOC, set for this test) around the solve.
#include <random>

#include <catch2/catch.hpp>

#include "ik/default_skeleton.hpp"
#include "ik/solver.hpp"
#include "ik_test_support.hpp"
#include "support/alloc_counter.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "this test is built with EIGEN_RUNTIME_NO_MALLOC"
#endif

using deixis::testing::g_allocations;

using namespace deixis;
using namespace deixis::ik;

TEST_CASE("a solve allocates nothing (FABRIK and CCD, cold and warm, reachable or not)", "[ik][realtime]") {
  deixis::testing::g_counting = true;
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  std::mt19937 rng(1);
  SkeletonPose out;
  IkResidual residual;
  for (int i = 0; i < 20; ++i) {
    Effectors e = test::effectors_of(s, test::natural_pose(s, rng));
    if (i % 4 == 3) e.fingertip_position_root += Eigen::Vector3f(0.0f, 0.5f, 2.0f);  // beyond reach
    IkJob job;
    job.skeleton = &s;
    job.effectors = e;
    job.settings.algorithm = alg;
    job.settings.deterministic = i % 2 == 0;
    job.warm_start = &out;
    job.output = &out;
    job.residual = &residual;
    const long before = g_allocations.load();
    Eigen::internal::set_is_malloc_allowed(false);
    const bool ok = job.Run();
    Eigen::internal::set_is_malloc_allowed(true);
    const long after = g_allocations.load();
    REQUIRE(ok);
    CHECK(after - before == 0);
  }
  // The counter counts: a heap allocation here is seen.
  const long before = g_allocations.load();
  auto* p = new int(3);
  CHECK(g_allocations.load() - before == 1);
  delete p;
}
