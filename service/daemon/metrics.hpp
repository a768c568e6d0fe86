#pragma once
// The daemon's figures: frames in and out, drops by cause, end-to-end
// latency percentiles (from a sample reaching the sending daemon to its
// output here, CLOCK_REALTIME on both: exact on one machine, as good as the
// clocks' synchronisation across two) and CPU use. Fixed storage.
#include <array>
#include <cmath>
#include <cstdint>

#include <sys/resource.h>

namespace deixis::service {

/// Latencies in 10 us buckets up to 10 ms, 100 us buckets up to 1 s, then
/// one overflow bucket.
class LatencyHistogram {
 public:
  static constexpr int kFine = 1000, kCoarse = 9900, kBuckets = kFine + kCoarse;
  void add(double us) noexcept {
    if (!(us >= 0.0)) us = 0.0;
    int b;
    if (us < 10000.0) b = int(us / 10.0);
    else if (us < 1e6) b = kFine + int((us - 10000.0) / 100.0);
    else b = kBuckets;
    ++counts_[std::size_t(b)];
    ++total_;
  }
  std::uint64_t count() const noexcept { return total_; }
  /// The q-quantile (0..1) in microseconds (its bucket's upper edge); 0 when empty.
  double quantile_us(double q) const noexcept {
    if (total_ == 0) return 0.0;
    std::uint64_t rank = std::uint64_t(std::ceil(q * double(total_)));
    if (rank == 0) rank = 1;
    std::uint64_t seen = 0;
    for (int b = 0; b <= kBuckets; ++b) {
      seen += counts_[std::size_t(b)];
      if (seen >= rank) return b < kFine ? (b + 1) * 10.0 : 10000.0 + (b - kFine + 1) * 100.0;
    }
    return 1e6;
  }
  void clear() noexcept {
    counts_.fill(0);
    total_ = 0;
  }

 private:
  std::array<std::uint32_t, kBuckets + 1> counts_{};
  std::uint64_t total_ = 0;
};

struct DaemonMetrics {
  std::uint64_t samples_in = 0;         ///< tracking samples taken from the source
  std::uint64_t samples_refused = 0;    ///< malformed or non-finite pose packets, bad replay rows
  std::uint64_t samples_failed = 0;     ///< retargeting or IK refused a sample
  std::uint64_t motion_sent = 0;        ///< motion packets queued to peers
  std::uint64_t motion_received = 0;    ///< motion packets taken from peers
  std::uint64_t packets_malformed = 0;  ///< authentic datagrams whose packet did not decode
  std::uint64_t motion_late = 0;        ///< older than a frame already held
  std::uint64_t rooms_received = 0, rooms_refused = 0;
  std::uint64_t frames_out = 0;         ///< renderer outputs (per avatar)
  std::uint64_t control_requests = 0, control_errors = 0;
  LatencyHistogram latency;             ///< end to end, per output of a live frame
};

/// Process CPU time (user + system), seconds.
inline double process_cpu_s() noexcept {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec) + double(u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_stime.tv_usec);
}

}  // namespace deixis::service
