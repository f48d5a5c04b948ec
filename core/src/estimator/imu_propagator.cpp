#include "licd/core/estimator/imu_propagator.hpp"

#include <algorithm>

namespace licd::estimator {

ImuPropagator::ImuPropagator(const ImuNoise& noise, double max_gap_s, bool use_fej)
    : noise_(noise), max_gap_s_(max_gap_s), use_fej_(use_fej) {}

bool ImuPropagator::feed(const ImuMeasurement& m) {
  if (!std::isfinite(m.t) || !m.w_m.allFinite() || !m.a_m.allFinite()) return false;
  if (!samples_.empty() && m.t <= samples_.back().t) return false;
  samples_.push_back(m);
  return true;
}

void ImuPropagator::discard_before(double t) {
  while (samples_.size() > 2 && samples_[1].t <= t) samples_.pop_front();
}

ImuMeasurement ImuPropagator::interpolate(double t) const {
  if (t <= samples_.front().t) return {t, samples_.front().w_m, samples_.front().a_m};
  if (t >= samples_.back().t) return {t, samples_.back().w_m, samples_.back().a_m};
  auto hi = std::lower_bound(samples_.begin(), samples_.end(), t,
                             [](const ImuMeasurement& m, double time) { return m.t < time; });
  const auto lo = std::prev(hi);
  const double s = (t - lo->t) / (hi->t - lo->t);
  return {t, (1.0 - s) * lo->w_m + s * hi->w_m, (1.0 - s) * lo->a_m + s * hi->a_m};
}

template <class F>
void ImuPropagator::for_each_interval(double t0, double t1, F&& f) const {
  ImuMeasurement a = interpolate(t0);
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t0,
                             [](double time, const ImuMeasurement& m) { return time < m.t; });
  for (; it != samples_.end() && it->t < t1; ++it) {
    f(a, *it);
    a = *it;
  }
  f(a, interpolate(t1));
}

Eigen::Vector3d ImuPropagator::angular_rate(double t, const Eigen::Vector3d& b_g) const {
  if (samples_.empty()) return Eigen::Vector3d::Zero();
  return interpolate(t).w_m - b_g;
}

PropagationStatus ImuPropagator::propagate(State& state, double t) {
  if (t < state.time) return PropagationStatus::kTargetInPast;
  if (samples_.empty() || newest_time() < t || oldest_time() > state.time) {
    return PropagationStatus::kNoData;
  }
  PropagationStatus status = PropagationStatus::kOk;
  Matrix15d Phi = Matrix15d::Identity();
  Matrix15d Q = Matrix15d::Zero();
  ImuState lin = use_fej_ ? state.imu_fej : state.imu;
  ImuState x = state.imu;
  for_each_interval(state.time, t, [&](const ImuMeasurement& a, const ImuMeasurement& b) {
    const double dt = b.t - a.t;
    if (dt <= 0.0) return;
    if (dt > max_gap_s_) status = PropagationStatus::kGap;
    // Midpoint of the two samples: second-order accurate for smooth motion.
    const Eigen::Vector3d w_m = 0.5 * (a.w_m + b.w_m);
    const Eigen::Vector3d a_m = 0.5 * (a.a_m + b.a_m);
    const ImuState x1 = integrate_step(x, w_m, a_m, dt);
    const Matrix15d Phi_k = transition_matrix(lin, x1, w_m, a_m, dt);
    Phi = (Phi_k * Phi).eval();
    Q = (Phi_k * Q * Phi_k.transpose()).eval() + discrete_noise(noise_, dt);
    x = x1;
    lin = x1;
    poses_.push(b.t, Pose{x.R_ItoG, x.p_IinG});
  });
  propagate_covariance(state, Phi, Q);
  state.imu = x;
  state.imu_fej = x;
  state.time = t;
  return status;
}

bool ImuPropagator::predict(const ImuState& x0, double t0, double t1, ImuState& x1) const {
  if (samples_.empty() || t1 < t0 || oldest_time() > t0) return false;
  const double t_end = std::min(t1, newest_time());
  x1 = x0;
  for_each_interval(t0, std::max(t0, t_end), [&x1](const ImuMeasurement& a, const ImuMeasurement& b) {
    const double dt = b.t - a.t;
    if (dt > 0.0) x1 = integrate_step(x1, 0.5 * (a.w_m + b.w_m), 0.5 * (a.a_m + b.a_m), dt);
  });
  return true;
}

void propagate_covariance(State& state, const Matrix15d& Phi, const Matrix15d& Q) {
  const int n = state.dimension();
  const int rest = n - kImuErrorSize;
  const Matrix15d P_II = state.P.topLeftCorner<15, 15>();
  state.P.topLeftCorner<15, 15>() = Phi * P_II * Phi.transpose() + Q;
  if (rest > 0) {
    const Eigen::MatrixXd P_Ix = Phi * state.P.topRightCorner(kImuErrorSize, rest);
    state.P.topRightCorner(kImuErrorSize, rest) = P_Ix;
    state.P.bottomLeftCorner(rest, kImuErrorSize) = P_Ix.transpose();
  }
  state.P.topLeftCorner<15, 15>() =
      0.5 * (state.P.topLeftCorner<15, 15>() + state.P.topLeftCorner<15, 15>().transpose()).eval();
}

}  // namespace licd::estimator
