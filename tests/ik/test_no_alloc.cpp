// One solve allocates nothing: a counting global operator new, plus Eigen's own
// run-time check (EIGEN_RUNTIME_NO_MALLOC, set for this test) around the solve.
#if defined(__GNUC__) && !defined(__clang__)
// Our replacement operator new is malloc and delete is free; GCC, seeing both
// inlined, takes them for a mismatched pair.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include <atomic>
#include <cstdlib>
#include <new>

#include <catch2/catch.hpp>

#include "ik/default_skeleton.hpp"
#include "ik/solver.hpp"
#include "ik_test_support.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "this test is built with EIGEN_RUNTIME_NO_MALLOC"
#endif

namespace {
std::atomic<long> g_news{0};
}

void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  ++g_news;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_news;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  ++g_news;
  return std::malloc(n ? n : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

using namespace deixis::ik;

TEST_CASE("a solve allocates nothing (FABRIK and CCD, cold and warm, reachable or not)", "[ik][realtime]") {
  const Skeleton s = default_skeleton();
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  std::mt19937 rng(1);
  SkeletonPose out;
  IkResidual residual;
  const long before_setup = g_news.load();
  (void)before_setup;
  for (int i = 0; i < 20; ++i) {
    Effectors e = test::effectors_of(s, test::natural_pose(s, rng));
    if (i % 4 == 3) e.tip_position_root += Eigen::Vector3f(0.0f, 0.5f, 2.0f);  // beyond reach
    IkJob job;
    job.skeleton = &s;
    job.effectors = e;
    job.settings.algorithm = alg;
    job.settings.deterministic = i % 2 == 0;
    job.warm_start = &out;
    job.output = &out;
    job.residual = &residual;
    const long before = g_news.load();
    Eigen::internal::set_is_malloc_allowed(false);
    const bool ok = job.Run();
    Eigen::internal::set_is_malloc_allowed(true);
    const long after = g_news.load();
    REQUIRE(ok);
    CHECK(after - before == 0);
  }
  // The counter counts: a heap allocation here is seen.
  const long before = g_news.load();
  auto* p = new int(3);
  CHECK(g_news.load() - before == 1);
  delete p;
}
