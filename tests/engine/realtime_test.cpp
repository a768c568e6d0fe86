// The per-frame path after construction: no heap allocation (a counting
// global operator new, and Eigen's own malloc guard), no lock (a counting
// pthread_mutex_lock interposed over libc's), no exception (noexcept).
#define EIGEN_RUNTIME_NO_MALLOC 1
#include <catch2/catch.hpp>

#include <pthread.h>

#include "engine/retargeter.hpp"
#include "support/alloc_counter.hpp"
#include "support/random_model.hpp"
#include "support/synthetic_session.hpp"

using deixis::testing::g_allocations;
using deixis::testing::g_locks;

using namespace deixis;

TEST_CASE("the counters see allocations and locks (the test can fail)", "[realtime]") {
  deixis::testing::g_counting = true;
  const long a0 = g_allocations, l0 = g_locks;
  // A direct call (a new-expression may be elided by the optimiser).
  void* volatile p = ::operator new(64);
  ::operator delete(p);
  pthread_mutex_t m = PTHREAD_MUTEX_INITIALIZER;
  pthread_mutex_lock(&m);
  pthread_mutex_unlock(&m);
  CHECK(g_allocations - a0 == 1);
  CHECK(g_locks - l0 == 1);
}

TEST_CASE("Retargeter::step allocates nothing, locks nothing, throws nothing", "[realtime]") {
  deixis::testing::g_counting = true;
  const auto model = testing::random_model(31);
  RetargeterConfig c;
  c.user_root_world.origin_world = Eigen::Vector3f(0, 1.6f, 0);
  std::vector<testing::DeicticAct> acts = {
      {testing::cylinder_target(-35, 0.5, 1.5), testing::cylinder_target(35, 0, 1.5), false},
      {testing::cylinder_target(35, -0.3, 0.45), testing::cylinder_target(0, -0.6, 0.4), true}};
  const auto frames = testing::synthetic_session(acts, c.user_root_world, c.avatar_root_world, 1.0f);
  for (Hand hand : {Hand::right, Hand::left}) {
    c.user_hand = hand;
    Retargeter r(model, c);
    static_assert(noexcept(r.step(frames[0].user, frames[0].user_target_world, frames[0].avatar_target_world)),
                  "the per-frame call must be noexcept");
    const long a0 = g_allocations, l0 = g_locks;
    int ok = 0;
    Eigen::internal::set_is_malloc_allowed(false);
    for (const auto& f : frames) ok += r.step(f.user, f.user_target_world, f.avatar_target_world) == StepStatus::ok;
    Eigen::internal::set_is_malloc_allowed(true);
    const long allocations = g_allocations - a0, locks = g_locks - l0;
    CHECK(ok == static_cast<int>(frames.size()));
    CHECK(allocations == 0);
    CHECK(locks == 0);
    CHECK(r.effectors().y.allFinite());
  }
}

TEST_CASE("the bare window forward allocates nothing", "[realtime]") {
  deixis::testing::g_counting = true;
  const auto model = testing::random_model(32);
  InputWindow user = InputWindow::Constant(0.5f), avatar = InputWindow::Constant(0.25f);
  ForwardScratch s;
  NetworkOutput y;
  const long a0 = g_allocations;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 100; ++k) forward_window(*model, user, avatar, y, s);
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(g_allocations - a0 == 0);
  CHECK(y.allFinite());
}
