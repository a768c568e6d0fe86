#pragma once
// ENet's allocator for deixisd: fixed pools of blocks (128 B to 16 KiB)
// carved once at start-up, so that sending and receiving packets on the
// per-frame path takes no heap allocation (ENet allocates a packet and a
// command per message). A request no pool can take falls back to malloc and
// is counted. Single-threaded, like ENet's use in the daemon.
#include <cstddef>
#include <cstdint>

namespace deixis::service {

struct EnetPoolStats {
  std::uint64_t pool_allocations = 0;
  std::uint64_t fallback_allocations = 0;  ///< malloc'd: larger than a block or a pool empty
  std::uint64_t in_use = 0;
};

/// Carves the pools and calls enet_initialize_with_callbacks, once per
/// process; later calls do nothing. False if ENet cannot start.
bool initialize_enet_with_pools() noexcept;
EnetPoolStats enet_pool_stats() noexcept;

}  // namespace deixis::service
