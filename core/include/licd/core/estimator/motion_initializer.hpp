#pragma once
// Initialization without a standstill, and recovery that continues the world frame.
//
// In motion the mean specific force over a short window, each sample rotated into the frame at
// the window's end with the gyro, is gravity plus the window's mean acceleration (the velocity
// change over the window divided by its length): the gravity direction comes out with an error
// of about |mean acceleration| / g, which the initial roll/pitch covariance states
// (MotionInitConfig::sigma_mean_accel). Velocity is unknown: zero with a wide prior. The LiDAR
// and camera updates then pin velocity and tilt down.
//
// Recovery (after an IMU gap, a divergence, a reset) seeds the new filter with the last good
// estimate: position and velocity extrapolated over the gap at constant velocity, heading at
// constant rate, roll/pitch from the window after the gap; the seed's covariance grows with the
// gap by the motion bounds (sigma_mean_accel, sigma_angular_accel), so that the first pose after
// recovery is continuous with the last good one within the reported uncertainty.
#include <deque>
#include <optional>

#include <Eigen/Core>

#include "licd/core/estimator/imu_propagator.hpp"
#include "licd/core/estimator/static_initializer.hpp"

namespace licd::estimator {

struct MotionInitConfig {
  bool enabled = true;              // start in motion when no still window comes
  double window_s = 1.0;            // IMU window of a start in motion, s
  double sigma_mean_accel = 0.5;    // m/s^2, 1-sigma of the window's mean acceleration
  double sigma_velocity = 1.0;      // m/s, initial 1-sigma of a start in motion
  double recovery_gap_s = 0.25;     // an IMU gap longer than this restarts the filter (s)
  double recovery_window_s = 0.2;   // IMU after the gap before the seeded restart, s
  double sigma_angular_accel = 1.0; // rad/s^2, 1-sigma of the angular acceleration over a gap
};

// What a restart keeps of the filter it replaces: the last good IMU state and its covariance
// (15x15, error order of state.hpp), with the angular rate at that time.
struct RecoverySeed {
  double time = 0.0;
  ImuState imu;
  Eigen::Matrix<double, 15, 15> P = Eigen::Matrix<double, 15, 15>::Identity();
  Eigen::Vector3d w_IinI = Eigen::Vector3d::Zero();  // bias-corrected rate at `time`
};

// Mean specific force over [t0, t1] expressed in the IMU frame at t1 (gyro-rotated, bias b_g
// removed from the rates). count: samples used.
Eigen::Vector3d rotated_mean_specific_force(const std::deque<ImuMeasurement>& samples, double t0, double t1,
                                            const Eigen::Vector3d& b_g, int* count = nullptr);

// R_ItoG with roll/pitch from gravity_aligned_rotation(f_inI) and the heading of R_heading.
Eigen::Matrix3d with_heading_of(const Eigen::Vector3d& f_inI, const Eigen::Matrix3d& R_heading);

class MotionInitializer {
 public:
  MotionInitializer(const StaticInitConfig& base, const MotionInitConfig& config) : base_(base), config_(config) {}
  // Start in motion once the buffer spans window_s (no prior: yaw 0, origin here, v = 0).
  std::optional<InitialState> try_initialize(const std::deque<ImuMeasurement>& samples) const;
  // Seeded restart once recovery_window_s of IMU data follows the gap.
  std::optional<InitialState> try_recover(const std::deque<ImuMeasurement>& samples, const RecoverySeed& seed) const;

 private:
  StaticInitConfig base_;
  MotionInitConfig config_;
};

}  // namespace licd::estimator
