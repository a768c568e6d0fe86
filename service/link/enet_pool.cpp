#include "enet_pool.hpp"

#include <cstdlib>
#include <new>

#include <enet/enet.h>

namespace deixis::service {

namespace {

struct Pool {
  std::size_t block = 0, count = 0;
  unsigned char* arena = nullptr;
  void* free_list = nullptr;

  void carve(std::size_t b, std::size_t n) {
    block = b;
    count = n;
    arena = static_cast<unsigned char*>(std::malloc(b * n));
    if (!arena) return;
    for (std::size_t i = n; i-- > 0;) {
      void* p = arena + i * b;
      *static_cast<void**>(p) = free_list;
      free_list = p;
    }
  }
  bool owns(const void* p) const noexcept {
    const unsigned char* c = static_cast<const unsigned char*>(p);
    return arena && c >= arena && c < arena + block * count;
  }
};

// Sizes cover ENet's packet and command records, motion packets, and
// reassembled room packets; counts cover hundreds of packets in flight.
Pool g_pools[4];
EnetPoolStats g_stats;
bool g_ready = false;

void* pool_malloc(std::size_t n) {
  for (Pool& p : g_pools) {
    if (n <= p.block && p.free_list) {
      void* out = p.free_list;
      p.free_list = *static_cast<void**>(out);
      ++g_stats.pool_allocations;
      ++g_stats.in_use;
      return out;
    }
  }
  ++g_stats.fallback_allocations;
  return std::malloc(n ? n : 1);
}

void pool_free(void* ptr) {
  if (!ptr) return;
  for (Pool& p : g_pools) {
    if (p.owns(ptr)) {
      *static_cast<void**>(ptr) = p.free_list;
      p.free_list = ptr;
      --g_stats.in_use;
      return;
    }
  }
  std::free(ptr);
}

void no_memory() { std::abort(); }

}  // namespace

bool initialize_enet_with_pools() noexcept {
  if (g_ready) return true;
  g_pools[0].carve(128, 8192);
  g_pools[1].carve(512, 4096);
  g_pools[2].carve(2048, 1024);
  g_pools[3].carve(16384 + 256, 64);
  ENetCallbacks callbacks{};
  callbacks.malloc = pool_malloc;
  callbacks.free = pool_free;
  callbacks.no_memory = no_memory;
  if (enet_initialize_with_callbacks(ENET_VERSION, &callbacks) != 0) return false;
  g_ready = true;
  return true;
}

EnetPoolStats enet_pool_stats() noexcept { return g_stats; }

}  // namespace deixis::service
