#include "licd/drivers/common/host_clock.hpp"

#include <ctime>

namespace licd {
namespace {

std::int64_t read_clock_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

std::int64_t host_monotonic_ns() { return read_clock_ns(CLOCK_MONOTONIC); }
std::int64_t host_realtime_ns() { return read_clock_ns(CLOCK_REALTIME); }

std::int64_t realtime_minus_monotonic_ns() {
  // Bracket the realtime read between two monotonic reads; keep the tightest of a few tries
  // so that preemption between the reads does not bias the offset.
  std::int64_t best_offset = 0;
  std::int64_t best_width = -1;
  for (int attempt = 0; attempt < 5; ++attempt) {
    const std::int64_t mono_before = read_clock_ns(CLOCK_MONOTONIC);
    const std::int64_t real = read_clock_ns(CLOCK_REALTIME);
    const std::int64_t mono_after = read_clock_ns(CLOCK_MONOTONIC);
    const std::int64_t width = mono_after - mono_before;
    if (best_width < 0 || width < best_width) {
      best_width = width;
      best_offset = real - (mono_before + width / 2);
    }
  }
  return best_offset;
}

}  // namespace licd
