#pragma once
// Latency histogram in 10 us buckets up to 10 ms (the last bucket collects the rest). Lock
// free: one writer thread, any reader.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <string>

#include "licd/daemon/status_board.hpp"

namespace licd::daemon {

class LatencyHistogram {
 public:
  static constexpr std::int64_t kBucketNs = 10'000;
  static constexpr std::size_t kBuckets = 1001;
  void add(std::int64_t ns) {
    const auto b = static_cast<std::size_t>(std::clamp<std::int64_t>(ns / kBucketNs, 0, kBuckets - 1));
    buckets_[b].fetch_add(1, std::memory_order_relaxed);
    count_.fetch_add(1, std::memory_order_relaxed);
    if (ns > max_ns_.load(std::memory_order_relaxed)) max_ns_.store(ns, std::memory_order_relaxed);
  }
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  // Upper edge of the bucket holding quantile q, in microseconds; -1 when empty.
  double quantile_us(double q) const {
    const std::uint64_t n = count();
    if (n == 0) return -1;
    const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n))));
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < kBuckets; ++b) {
      seen += buckets_[b].load(std::memory_order_relaxed);
      if (seen >= rank) return static_cast<double>((b + 1) * kBucketNs) / 1e3;
    }
    return static_cast<double>(kBuckets * kBucketNs) / 1e3;
  }
  // The largest latency seen (exact), in microseconds; -1 when empty.
  double max_us() const { return count() == 0 ? -1 : static_cast<double>(max_ns_.load(std::memory_order_relaxed)) / 1e3; }

 private:
  std::array<std::atomic<std::uint64_t>, kBuckets> buckets_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> max_ns_{0};
};

// The histogram's figures in the status JSON under group (samples, p50_us, p99_us, max_us).
inline void register_latency_status(StatusBoard& board, const std::string& group, const LatencyHistogram* h) {
  board.add_number(group, "samples", [h] { return static_cast<double>(h->count()); });
  board.add_number(group, "p50_us", [h] { return h->quantile_us(0.5); });
  board.add_number(group, "p99_us", [h] { return h->quantile_us(0.99); });
  board.add_number(group, "max_us", [h] { return h->max_us(); });
}

}  // namespace licd::daemon
