#include "licd/daemon/health.hpp"

#include <algorithm>
#include <cmath>

namespace licd::daemon {

namespace {

Finding make_finding(TrackingStatus severity, HealthCause cause, std::uint8_t sensors) {
  Finding f;
  f.severity = severity;
  f.cause = cause;
  f.sensors = sensors;
  return f;
}

int rank(TrackingStatus s) {
  return s == TrackingStatus::kLost ? 2 : (s == TrackingStatus::kTracking ? 0 : 1);
}

// The worse of two findings; the first among equals.
const Finding& worse(const Finding& a, const Finding& b) { return rank(b.severity) > rank(a.severity) ? b : a; }

}  // namespace

void RejectionRate::expire(double t) {
  while (!entries_.empty() && entries_.front().t <= t - window_s_) {
    candidates_ -= entries_.front().candidates;
    rejected_ -= entries_.front().rejected;
    entries_.pop_front();
  }
}

void RejectionRate::add(double t, int candidates, int rejected) {
  if (candidates <= 0) return;
  entries_.push_back({t, candidates, rejected});
  candidates_ += candidates;
  rejected_ += rejected;
  expire(t);
}

std::optional<double> RejectionRate::rate(double t, int min_candidates) const {
  long candidates = 0, rejected = 0;
  for (const Entry& e : entries_) {
    if (e.t <= t - window_s_) continue;
    candidates += e.candidates;
    rejected += e.rejected;
  }
  if (candidates < min_candidates || candidates == 0) return std::nullopt;
  return static_cast<double>(rejected) / static_cast<double>(candidates);
}

FilterHealthMonitor::FilterHealthMonitor(const HealthLimits& limits)
    : limits_(limits), lidar_rejections_(limits.rejection_window_s), camera_rejections_(limits.rejection_window_s) {}

void FilterHealthMonitor::on_update(std::uint8_t sensor, double t, int candidates, int rejected) {
  (sensor == kSensorLidar ? lidar_rejections_ : camera_rejections_).add(t, candidates, rejected);
}

void FilterHealthMonitor::on_frame(double t, int features) {
  last_frame_t_ = t;
  if (features >= limits_.min_features) {
    starved_ = false;
    return;
  }
  if (!starved_) starved_since_ = t;
  starved_ = true;
}

void FilterHealthMonitor::on_lidar_degeneracy(double t, std::span<const Eigen::Vector3d> unmeasured_inG) {
  if (unmeasured_inG.empty()) return;
  Finding f = make_finding(TrackingStatus::kDegraded, HealthCause::kDegenerate, kSensorLidar);
  f.unconstrained_count = static_cast<std::uint8_t>(std::min<std::size_t>(unmeasured_inG.size(), 3));
  Eigen::Vector3d a = unmeasured_inG.front().normalized();
  // One sign for a direction (an axis has two): the largest component positive.
  Eigen::Index largest = 0;
  a.cwiseAbs().maxCoeff(&largest);
  if (a(largest) < 0) a = -a;
  for (int i = 0; i < 3; ++i) f.unconstrained_inG[i] = static_cast<float>(a(i));
  degeneracy_ = {f, t + limits_.fault_hold_s};
}

void FilterHealthMonitor::on_sensor_fault(std::uint8_t sensor, HealthCause cause, double t) {
  Held& held = sensor == kSensorLidar ? lidar_fault_ : camera_fault_;
  held = {make_finding(TrackingStatus::kDegraded, cause, sensor), t + limits_.fault_hold_s};
}

void FilterHealthMonitor::on_state(double /*t*/, const Eigen::Vector3d& v_IinG, const Eigen::Vector3d& b_a,
                                   const Eigen::Vector3d& b_g, const Eigen::Matrix3d& P_pos) {
  const double sigma_max = std::sqrt(std::max(P_pos.diagonal().maxCoeff(), 0.0));
  if (!v_IinG.allFinite() || !b_a.allFinite() || !b_g.allFinite() || !P_pos.allFinite()) {
    state_finding_ = make_finding(TrackingStatus::kLost, HealthCause::kNonFinite, kSensorImu);
  } else if (v_IinG.norm() > limits_.max_speed_mps) {
    state_finding_ = make_finding(TrackingStatus::kLost, HealthCause::kVelocityBound, kSensorImu);
  } else if (b_a.norm() > limits_.max_accel_bias || b_g.norm() > limits_.max_gyro_bias) {
    state_finding_ = make_finding(TrackingStatus::kLost, HealthCause::kBiasBound, kSensorImu);
  } else if (sigma_max > limits_.lost_position_sigma_m) {
    state_finding_ = make_finding(TrackingStatus::kLost, HealthCause::kCovarianceGrowth, 0);
  } else if (sigma_max > limits_.max_position_sigma_m) {
    state_finding_ = make_finding(TrackingStatus::kDegraded, HealthCause::kCovarianceGrowth, 0);
  } else {
    state_finding_ = Finding{};
  }
}

Finding FilterHealthMonitor::finding(double t) const {
  Finding out = state_finding_;
  auto held = [&](const Held& h) {
    if (t <= h.until) out = worse(out, h.finding);
  };
  held(lidar_fault_);
  held(camera_fault_);
  auto rejections = [&](const RejectionRate& r, std::uint8_t sensor) {
    const auto rate = r.rate(t, limits_.min_rejection_candidates);
    if (rate && *rate > limits_.max_rejection_rate) {
      out = worse(out, make_finding(TrackingStatus::kDegraded, HealthCause::kChi2Rejections, sensor));
    }
  };
  rejections(lidar_rejections_, kSensorLidar);
  rejections(camera_rejections_, kSensorCamera);
  // Starved while frames still come (a silent camera is the stream monitor's finding).
  if (starved_ && t - starved_since_ >= limits_.starvation_s && t - last_frame_t_ <= limits_.starvation_s) {
    out = worse(out, make_finding(TrackingStatus::kDegraded, HealthCause::kFeatureStarvation, kSensorCamera));
  }
  held(degeneracy_);
  return out;
}

bool SweepOrderMonitor::accept(double t_start, double span_s) {
  if (last_start_ && t_start < *last_start_ + 0.5 * *last_span_) {
    ++rejected_;
    return false;
  }
  last_start_ = t_start;
  last_span_ = std::max(span_s, 0.0);
  return true;
}

// FNV-1a over every 4th pixel of every 2nd row (a frozen driver repeats the buffer exactly; a
// live sensor's noise changes many of these bytes) and the mean of the same pixels.
ImageVerdict ImageMonitor::observe(std::span<const std::uint8_t> pixels, int width, int height, std::size_t stride) {
  std::uint64_t hash = 1469598103934665603ull;
  std::uint64_t sum = 0, n = 0;
  for (int y = 0; y < height; y += 2) {
    const std::size_t row = static_cast<std::size_t>(y) * stride;
    if (row + static_cast<std::size_t>(width) > pixels.size()) break;
    for (int x = 0; x < width; x += 4) {
      const std::uint8_t p = pixels[row + static_cast<std::size_t>(x)];
      hash = (hash ^ p) * 1099511628211ull;
      sum += p;
      ++n;
    }
  }
  repeats_ = (last_hash_ && *last_hash_ == hash) ? repeats_ + 1 : 0;
  last_hash_ = hash;
  if (n > 0 && static_cast<double>(sum) / static_cast<double>(n) < limits_.dark_mean) return ImageVerdict::kDark;
  if (repeats_ + 1 >= limits_.frozen_frames) return ImageVerdict::kFrozen;
  return ImageVerdict::kOk;
}

void HealthStateMachine::begin_recovery(HealthCause why) {
  recovering_ = true;
  recovery_cause_ = why;
  initialized_since_.reset();
  imu_only_since_.reset();
}

Health HealthStateMachine::update(const HealthInputs& in) {
  if (reset_counter_ && in.reset_counter != *reset_counter_) begin_recovery(in.reset_cause);
  reset_counter_ = in.reset_counter;
  if (in.initialized && !initialized_since_) initialized_since_ = in.t;
  if (!in.initialized) initialized_since_.reset();
  if (recovering_ && initialized_since_ && in.t - *initialized_since_ >= limits_.recovery_hold_s) recovering_ = false;
  const std::uint8_t aiding = in.enabled & static_cast<std::uint8_t>(~kSensorImu);
  const bool imu_only = in.initialized && aiding != 0 && (in.contributing & aiding) == 0;
  if (!imu_only) imu_only_since_.reset();
  else if (!imu_only_since_) imu_only_since_ = in.t;
  return decide(in);
}

// Precedence: no estimate, IMU lost / non-finite / out of bounds (lost), recovering, only the
// IMU left, silent sensors, the filter monitors' findings, tracking.
Health HealthStateMachine::decide(const HealthInputs& in) {
  auto health = [](TrackingStatus s, HealthCause c, std::uint8_t sensors) {
    Health h;
    h.state = s;
    h.cause = c;
    h.cause_sensors = sensors;
    return h;
  };
  auto from_finding = [](const Finding& f) {
    Health h;
    h.state = f.severity;
    h.cause = f.cause;
    h.cause_sensors = f.sensors;
    h.unconstrained_count = f.unconstrained_count;
    h.unconstrained_inG = f.unconstrained_inG;
    return h;
  };
  if (!in.initialized) {
    return recovering_ ? health(TrackingStatus::kRecovering, recovery_cause_, 0)
                       : health(TrackingStatus::kInitializing, HealthCause::kWaitingForInit, 0);
  }
  if ((in.enabled & kSensorImu) && !(in.alive & kSensorImu)) {
    return health(TrackingStatus::kLost, HealthCause::kSensorSilent, kSensorImu);
  }
  if (!in.finite) return health(TrackingStatus::kLost, HealthCause::kNonFinite, 0);
  if (in.filter.severity == TrackingStatus::kLost) return from_finding(in.filter);
  if (recovering_) return health(TrackingStatus::kRecovering, recovery_cause_, 0);
  const std::uint8_t aiding = in.enabled & static_cast<std::uint8_t>(~kSensorImu);
  if (imu_only_since_ && in.t - *imu_only_since_ >= limits_.imu_only_timeout_s) {
    return health(TrackingStatus::kDegraded, HealthCause::kImuOnly, aiding);
  }
  const std::uint8_t silent = in.enabled & static_cast<std::uint8_t>(~in.alive);
  if (silent != 0) return health(TrackingStatus::kDegraded, HealthCause::kSensorSilent, silent);
  // The LiDAR's unmeasured directions are the estimate's only while the camera does not
  // measure them (a corridor in LI; in LIC the camera's features constrain the axis).
  const bool covered = in.filter.cause == HealthCause::kDegenerate && (in.contributing & kSensorCamera);
  if (in.filter.any() && !covered) return from_finding(in.filter);
  return health(TrackingStatus::kTracking, HealthCause::kNone, 0);
}

std::optional<std::string> HealthJournal::observe(const Health& h) {
  Health key = h;
  key.unconstrained_inG = {};  // the direction's wobble from scan to scan is no change
  if (last_ && *last_ == key) return std::nullopt;
  std::string line = "health: ";
  if (last_) line += std::string(to_string(last_->state)) + " -> ";
  line += describe(h);
  last_ = key;
  return line;
}

}  // namespace licd::daemon
