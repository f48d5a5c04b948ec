#pragma once
// The rate a stream really delivers, against the configured one (the IMU's rate_hz): a 400 Hz
// configuration fed at 100 Hz gets wrong noise densities and propagation steps and says
// nothing. Measured over windows of sensor time (independent of a replay's speed); a window
// off by more than the tolerance is a mismatch, reported once when it starts and once when the
// rate is back. observe() on one thread (the driver's); the readers on any.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace licd::daemon {

class RateMonitor {
 public:
  enum class Change { kNone, kMismatch, kRecovered };

  RateMonitor(double configured_hz, double tolerance = 0.1, std::int64_t window_ns = 1'000'000'000)
      : configured_hz_(configured_hz), tolerance_(tolerance), window_ns_(window_ns) {}

  // One sample at sensor time t_ns. Returns what changed with the window it closed, if any.
  // A step back of the sensor time, or a gap over 2 windows, restarts the window (a gap is
  // an outage, not a rate).
  Change observe(std::int64_t t_ns) {
    if (samples_ == 0 || t_ns < window_start_ns_ || t_ns - last_ns_ > 2 * window_ns_) {
      window_start_ns_ = last_ns_ = t_ns;
      samples_ = 1;
      return Change::kNone;
    }
    ++samples_;
    last_ns_ = t_ns;
    const std::int64_t span = t_ns - window_start_ns_;
    if (span < window_ns_) return Change::kNone;
    const double hz = static_cast<double>(samples_ - 1) * 1e9 / static_cast<double>(span);
    measured_hz_.store(hz, std::memory_order_relaxed);
    window_start_ns_ = t_ns;
    samples_ = 1;
    const bool off = configured_hz_ > 0 && std::abs(hz / configured_hz_ - 1.0) > tolerance_;
    const bool was_off = mismatch_.exchange(off, std::memory_order_relaxed);
    if (off && !was_off) {
      mismatches_.fetch_add(1, std::memory_order_relaxed);
      return Change::kMismatch;
    }
    return !off && was_off ? Change::kRecovered : Change::kNone;
  }

  double configured_hz() const { return configured_hz_; }
  // NaN until a full window was seen.
  double measured_hz() const { return measured_hz_.load(std::memory_order_relaxed); }
  bool mismatch() const { return mismatch_.load(std::memory_order_relaxed); }
  std::uint64_t mismatches() const { return mismatches_.load(std::memory_order_relaxed); }

  // The log line for a change ("imu: configured rate_hz 400 but 100.0 Hz arrive ...").
  std::string describe(const std::string& stream, Change change) const {
    char text[200];
    if (change == Change::kMismatch) {
      std::snprintf(text, sizeof text,
                    "%s: configured rate_hz %.6g but %.1f Hz arrive (more than %.0f %% off): "
                    "check the sensor's output configuration or rate_hz",
                    stream.c_str(), configured_hz_, measured_hz(), tolerance_ * 100);
    } else {
      std::snprintf(text, sizeof text, "%s: rate back to %.1f Hz (configured %.6g)", stream.c_str(),
                    measured_hz(), configured_hz_);
    }
    return text;
  }

 private:
  const double configured_hz_;
  const double tolerance_;
  const std::int64_t window_ns_;
  std::int64_t window_start_ns_ = 0, last_ns_ = 0;
  std::uint64_t samples_ = 0;
  std::atomic<double> measured_hz_{std::nan("")};
  std::atomic<bool> mismatch_{false};
  std::atomic<std::uint64_t> mismatches_{0};
};

}  // namespace licd::daemon
