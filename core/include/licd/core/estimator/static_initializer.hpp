#pragma once
// Static initialization from a standstill (no ground truth ever): the mean specific force over
// a still window gives the gravity direction (roll, pitch; yaw set to zero), the mean rate the
// gyro bias; velocity is zero. By default the filter starts as soon as a still window is seen
// (zero-velocity updates hold it while still). With wait_for_motion, it starts at the end of a
// still window that is followed by IMU excitation (the onset of motion). Without a still window,
// MotionInitializer (motion_initializer.hpp) starts in motion.
#include <deque>
#include <optional>

#include <Eigen/Core>

#include "licd/core/estimator/imu_propagator.hpp"
#include "licd/core/estimator/state.hpp"

namespace licd::estimator {

struct StaticInitConfig {
  double window_s = 0.5;            // length of the still window, s
  double still_accel_std = 0.1;     // max spread of the specific force when still, m/s^2
  double still_gyro_std = 0.02;     // max spread of the rate when still, rad/s
  double motion_accel_std = 0.3;    // min spread of the specific force for motion, m/s^2
  // Waiting for the onset of motion had the first LI pose 7.6 s into lic-sim's V1_01 (2 s rest,
  // 4.5 s on the ground); starting at rest, zero-velocity updates hold the filter until the motion
  // (first pose 0.5 s, ATE 0.005 m instead of 0.020 m; docs/initialization.md).
  bool wait_for_motion = false;
  double sigma_roll_pitch = 0.01;   // rad, initial 1-sigma
  double sigma_yaw = 1e-4;          // rad (yaw is fixed by definition at initialization)
  double sigma_velocity = 0.01;     // m/s
  double sigma_position = 1e-4;     // m (origin fixed by definition)
  double sigma_gyro_bias = 5e-3;    // rad/s
  double sigma_accel_bias = 0.05;   // m/s^2
};

struct InitialState {
  double time = 0.0;
  ImuState imu;
  Eigen::Matrix<double, 15, 15> P;
};

// Statistics of a stretch of IMU data.
struct ImuWindowStats {
  int count = 0;
  Eigen::Vector3d mean_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_a = Eigen::Vector3d::Zero();
  double accel_std = 0.0;  // sqrt(trace(cov(a_m))), m/s^2
  double gyro_std = 0.0;   // sqrt(trace(cov(w_m))), rad/s
};
ImuWindowStats window_stats(const std::deque<ImuMeasurement>& samples, double t0, double t1);

// True when the window [t_end - window_s, t_end] looks still.
bool is_still(const ImuWindowStats& stats, const StaticInitConfig& config);

class StaticInitializer {
 public:
  explicit StaticInitializer(const StaticInitConfig& config) : config_(config) {}
  // Tries to initialize from the buffered samples; returns the initial state on success.
  std::optional<InitialState> try_initialize(const std::deque<ImuMeasurement>& samples) const;
  // Builds the initial state from a still window's statistics.
  InitialState from_still_window(const ImuWindowStats& stats, double time) const;

 private:
  StaticInitConfig config_;
};

// R_ItoG with zero yaw whose z axis is aligned with the measured up direction (a_m at rest).
Eigen::Matrix3d gravity_aligned_rotation(const Eigen::Vector3d& a_m_mean);

}  // namespace licd::estimator
