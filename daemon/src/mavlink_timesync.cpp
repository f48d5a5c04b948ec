#include "licd/daemon/mavlink_timesync.hpp"

#include <algorithm>
#include <cmath>

namespace licd::daemon {
namespace {

constexpr double kMinHalfRttNs = 10'000;        // weights: never trust one answer beyond 10 us
constexpr std::int64_t kMinSkewSpanNs = 2'000'000'000;  // fit a skew only over >= 2 s of samples
constexpr std::size_t kMinSkewSamples = 6;
constexpr std::size_t kMinScatterSamples = 8;  // residuals this many: the uncertainty from their scatter

}  // namespace

bool TimesyncEstimator::add(std::int64_t ts1_ns, std::int64_t tc1_ns, std::int64_t rx_ns) {
  const std::int64_t rtt = rx_ns - ts1_ns;
  if (rtt < 0 || rtt > options_.max_rtt_ns || tc1_ns <= 0) {
    ++counters_.rejected_rtt;
    return false;
  }
  const std::int64_t t_mid = ts1_ns + rtt / 2;
  const Sample s{t_mid, static_cast<double>(tc1_ns - t_mid), std::max(static_cast<double>(rtt) / 2, kMinHalfRttNs)};
  if (is_outlier(s)) {
    ++counters_.rejected_outlier;
    if (++consecutive_outliers_ < options_.outliers_before_restart) return false;
    ++counters_.restarts;  // the autopilot's clock jumped: start over from this answer
    window_.clear();
  }
  consecutive_outliers_ = 0;
  window_.push_back(s);
  if (window_.size() > options_.window) window_.pop_front();
  ++counters_.accepted;
  fit();
  estimate_.rtt_ns = static_cast<double>(rtt);
  return true;
}

bool TimesyncEstimator::is_outlier(const Sample& s) const {
  if (window_.size() < 3) return false;
  const double predicted = estimate_.offset_ns + estimate_.skew * static_cast<double>(s.t_mid_ns - estimate_.t_ref_ns);
  const double gate = std::max(4 * residual_rms_ns_ + s.half_rtt_ns, static_cast<double>(options_.gate_floor_ns));
  return std::abs(s.offset_ns - predicted) > gate;
}

// Weighted least squares of offset = a + b (t - t_ref) with t_ref the newest sample.
void TimesyncEstimator::fit() {
  const std::int64_t t_ref = window_.back().t_mid_ns;
  const bool with_skew = window_.size() >= kMinSkewSamples && t_ref - window_.front().t_mid_ns >= kMinSkewSpanNs;
  double sw = 0, swt = 0, swtt = 0, swy = 0, swty = 0, min_half_rtt = window_.front().half_rtt_ns;
  for (const Sample& s : window_) {
    const double w = 1.0 / (s.half_rtt_ns * s.half_rtt_ns);
    const double t = static_cast<double>(s.t_mid_ns - t_ref) * 1e-9;  // s: keeps the sums well scaled
    sw += w;
    swt += w * t;
    swtt += w * t * t;
    swy += w * s.offset_ns;
    swty += w * t * s.offset_ns;
    min_half_rtt = std::min(min_half_rtt, s.half_rtt_ns);
  }
  double a = swy / sw, b = 0, var_a = 1.0 / sw;
  const double det = sw * swtt - swt * swt;
  if (with_skew && det > 0) {
    a = (swtt * swy - swt * swty) / det;
    b = (sw * swty - swt * swy) / det;
    var_a = swtt / det;
  }
  // The weights give each sample's error relative to the others (rtt / 2 bounds it, a
  // pessimistic 1-sigma); the residuals give the real scale (chi-square per degree of freedom),
  // once there are enough of them to say (below that, never less than the bound).
  double chi2 = 0, rss = 0;
  for (const Sample& s : window_) {
    const double r = s.offset_ns - (a + b * static_cast<double>(s.t_mid_ns - t_ref) * 1e-9);
    chi2 += r * r / (s.half_rtt_ns * s.half_rtt_ns);
    rss += r * r;
  }
  const std::size_t n = window_.size();
  const std::size_t parameters = (with_skew && det > 0) ? 2 : 1;
  const double chi2_per_dof = n > parameters ? chi2 / static_cast<double>(n - parameters) : 1.0;
  const double dof_scale = n >= kMinScatterSamples ? chi2_per_dof : std::max(1.0, chi2_per_dof);
  residual_rms_ns_ = std::sqrt(rss / static_cast<double>(n));
  estimate_.valid = true;
  estimate_.offset_ns = a;
  estimate_.skew = b * 1e-9;  // ns per s -> dimensionless
  estimate_.uncertainty_ns = std::sqrt(var_a * dof_scale);
  estimate_.asymmetry_bound_ns = min_half_rtt;
  estimate_.t_ref_ns = t_ref;
  estimate_.samples = n;
}

std::int64_t TimesyncEstimator::to_autopilot_ns(std::int64_t t_ns) const {
  if (!estimate_.valid) return t_ns;
  const double offset = estimate_.offset_ns + estimate_.skew * static_cast<double>(t_ns - estimate_.t_ref_ns);
  return t_ns + static_cast<std::int64_t>(std::llround(offset));
}

}  // namespace licd::daemon
