#pragma once
// licd's side of MAVLink TIMESYNC (https://mavlink.io/en/services/timesync.html): from the
// answers to its own requests, the offset and skew of the autopilot's clock against licd's
// CLOCK_MONOTONIC. Pure computation (times are passed in).
//
// One exchange: licd sends ts1 = its time; the autopilot answers tc1 = its time; licd receives it
// at t_rx. With symmetric delays the autopilot read its clock at licd's t_mid = (ts1 + t_rx) / 2,
// so offset = tc1 - t_mid, and any asymmetry is bounded by rtt / 2 = (t_rx - ts1) / 2.
// Filtering: answers with a round trip above max_rtt are rejected (PX4 does the same, 10 ms); the
// rest are fitted with a line offset(t) = offset + skew (t - t_last) over a window, weighted by
// 1 / (rtt / 2)^2 (short round trips bound the asymmetry best); an answer that disagrees with
// the fit by more than the gate is an outlier, and a run of outliers means the autopilot's clock
// jumped (a reboot): the window restarts.
#include <cstdint>
#include <deque>

namespace licd::daemon {

struct TimesyncOptions {
  std::int64_t max_rtt_ns = 10'000'000;
  std::size_t window = 32;
  std::int64_t gate_floor_ns = 200'000;  // the outlier gate is never tighter than this
  int outliers_before_restart = 8;
};

struct TimesyncEstimate {
  bool valid = false;
  double offset_ns = 0;       // autopilot time - licd time, at t_ref_ns
  double skew = 0;            // d(offset)/dt (dimensionless; 1e-6 = 1 ppm)
  double uncertainty_ns = 0;  // 1-sigma of offset from the fit
  double asymmetry_bound_ns = 0;  // min rtt / 2 in the window: what no averaging can remove
  double rtt_ns = 0;          // of the last accepted answer
  std::int64_t t_ref_ns = 0;  // licd time of the newest sample
  std::size_t samples = 0;    // in the window
};

struct TimesyncCounters {
  std::uint64_t accepted = 0;
  std::uint64_t rejected_rtt = 0;
  std::uint64_t rejected_outlier = 0;
  std::uint64_t restarts = 0;
};

class TimesyncEstimator {
 public:
  explicit TimesyncEstimator(TimesyncOptions options = {}) : options_(options) {}

  // An answer to licd's request sent at ts1_ns (licd time), tc1_ns (autopilot time), received at
  // rx_ns (licd time). True if used.
  bool add(std::int64_t ts1_ns, std::int64_t tc1_ns, std::int64_t rx_ns);
  const TimesyncEstimate& estimate() const { return estimate_; }
  const TimesyncCounters& counters() const { return counters_; }
  // The autopilot's time at licd time t_ns (t_ns itself while no estimate).
  std::int64_t to_autopilot_ns(std::int64_t t_ns) const;

 private:
  struct Sample {
    std::int64_t t_mid_ns;
    double offset_ns;
    double half_rtt_ns;
  };
  bool is_outlier(const Sample& s) const;
  void fit();

  TimesyncOptions options_;
  std::deque<Sample> window_;
  TimesyncEstimate estimate_;
  TimesyncCounters counters_;
  int consecutive_outliers_ = 0;
  double residual_rms_ns_ = 0;
};

}  // namespace licd::daemon
