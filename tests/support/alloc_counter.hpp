#pragma once
// Counters fed by the replacement operator new and pthread_mutex_lock in
// alloc_counter.cpp (a separate file so the compiler cannot pair them up).
#include <atomic>

namespace deixis::testing {
extern std::atomic<bool> g_counting;
extern std::atomic<long> g_allocations;
extern std::atomic<long> g_locks;
}  // namespace deixis::testing
