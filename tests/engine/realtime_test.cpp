// The per-frame path after construction: no heap allocation (a counting
// global operator new, and Eigen's own malloc guard), no lock (a counting
// pthread_mutex_lock interposed over libc's), no exception (noexcept).
#define EIGEN_RUNTIME_NO_MALLOC 1
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <dlfcn.h>
#include <new>
#include <pthread.h>

#include "engine/retargeter.hpp"
#include "support/random_model.hpp"
#include "support/synthetic_session.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<long> g_locks{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  ++g_allocations;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
// Every form is replaced, so that each delete meets a new of its own family.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  ++g_allocations;
  const std::size_t al = static_cast<std::size_t>(a);
  return std::aligned_alloc(al, (n + al - 1) / al * al);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

extern "C" int pthread_mutex_lock(pthread_mutex_t* m) {
  ++g_locks;
  using Fn = int (*)(pthread_mutex_t*);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "pthread_mutex_lock"));
  return real(m);
}

using namespace deixis;

TEST_CASE("the counters see allocations and locks (the test can fail)", "[realtime]") {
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
