#pragma once
// IMU propagation of the filter state between updates: buffers samples, integrates the mean
// with the closed-form model (imu_model.hpp), composes the 15x15 transition and noise over the
// interval and applies them to the covariance once (the rest of the state is static).
//
// Consistency: first-estimates Jacobians (FEJ, Huang et al.) when enabled. Each step is
// linearized at the estimate the previous step produced (state.imu_fej), never at an
// updated one, so the filter does not gain spurious information along yaw and global
// position. Clones and landmarks keep their first estimates for the measurement Jacobians.
#include <deque>

#include <Eigen/Core>

#include "licd/core/estimator/imu_model.hpp"
#include "licd/core/estimator/pose_buffer.hpp"
#include "licd/core/estimator/state.hpp"
#include "licd/core/measurements.hpp"

namespace licd::estimator {

struct ImuMeasurement {
  double t = 0.0;  // s, IMU clock
  Eigen::Vector3d w_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_m = Eigen::Vector3d::Zero();
};

enum class PropagationStatus {
  kOk,
  kGap,          // propagated, but across an interval longer than max_gap_s (noise inflated)
  kNoData,       // the IMU buffer does not reach the target time: not propagated
  kTargetInPast  // target before the state time: not propagated
};

class ImuPropagator {
 public:
  ImuPropagator(const ImuNoise& noise, double max_gap_s, bool use_fej);

  // Buffers a sample; out-of-order or non-finite samples are rejected (returns false).
  bool feed(const ImuMeasurement& m);
  // Propagates mean and covariance of `state` to IMU time t. On success state.time == t,
  // state.imu_fej == state.imu.
  PropagationStatus propagate(State& state, double t);
  // Mean-only propagation of an IMU state from t0 to t1 (IMU-rate output, no filter change).
  bool predict(const ImuState& x0, double t0, double t1, ImuState& x1) const;
  // Bias-corrected angular rate at t (interpolated), for cloning.
  Eigen::Vector3d angular_rate(double t, const Eigen::Vector3d& b_g) const;

  double newest_time() const { return samples_.empty() ? -1e300 : samples_.back().t; }
  double oldest_time() const { return samples_.empty() ? 1e300 : samples_.front().t; }
  const std::deque<ImuMeasurement>& samples() const { return samples_; }
  const PoseBuffer& pose_buffer() const { return poses_; }
  // Drops samples older than t (keeping the one at or just before it).
  void discard_before(double t);

 private:
  ImuMeasurement interpolate(double t) const;
  // Calls f(a, b) for each measurement interval covering [t0, t1] in order, the end points
  // interpolated; allocates nothing (it runs on the IMU-rate pose path).
  template <class F>
  void for_each_interval(double t0, double t1, F&& f) const;

  ImuNoise noise_;
  double max_gap_s_;
  bool use_fej_;
  std::deque<ImuMeasurement> samples_;
  PoseBuffer poses_;
};

// Applies a composed IMU transition to the covariance: P_II = Phi P_II Phi^T + Q,
// P_I,x = Phi P_I,x for every other variable x.
void propagate_covariance(State& state, const Matrix15d& Phi, const Matrix15d& Q);

}  // namespace licd::estimator
