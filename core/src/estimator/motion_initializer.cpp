#include "licd/core/estimator/motion_initializer.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "licd/core/conventions.hpp"
#include "licd/core/so3.hpp"

namespace licd::estimator {
namespace {

// Heading of a rotation: the azimuth in G of the IMU x axis (y when x is near vertical).
double heading(const Eigen::Matrix3d& R_ItoG, const Eigen::Vector3d& axis_inI) {
  const Eigen::Vector3d a_inG = R_ItoG * axis_inI;
  return std::atan2(a_inG.y(), a_inG.x());
}

// Roll/pitch covariance of a gravity direction with error sigma_rad per horizontal axis, yaw
// sigma_yaw; mapped into the right (I-frame) perturbation of R_ItoG.
Eigen::Matrix3d attitude_covariance(const Eigen::Matrix3d& R_ItoG, double sigma_rad, double sigma_yaw) {
  const Eigen::Vector3d sig_G(sigma_rad, sigma_rad, sigma_yaw);
  const Eigen::Matrix3d R_GtoI = R_ItoG.transpose();
  return R_GtoI * sig_G.array().square().matrix().asDiagonal() * R_GtoI.transpose();
}

}  // namespace

Eigen::Vector3d rotated_mean_specific_force(const std::deque<ImuMeasurement>& samples, double t0, double t1,
                                            const Eigen::Vector3d& b_g, int* count) {
  // Integrate backwards from t1: R_ktoEnd maps sample k's frame into the frame at t1.
  Eigen::Matrix3d R_ktoEnd = Eigen::Matrix3d::Identity();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  const ImuMeasurement* later = nullptr;
  for (auto it = samples.rbegin(); it != samples.rend(); ++it) {
    if (it->t > t1) continue;
    if (it->t < t0) break;
    if (later != nullptr) {
      const double dt = later->t - it->t;
      R_ktoEnd = R_ktoEnd * so3::exp(0.5 * dt * (it->w_m + later->w_m - 2.0 * b_g)).transpose();
    }
    sum += R_ktoEnd * it->a_m;
    ++n;
    later = &*it;
  }
  if (count != nullptr) *count = n;
  return n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
}

Eigen::Matrix3d with_heading_of(const Eigen::Vector3d& f_inI, const Eigen::Matrix3d& R_heading) {
  const Eigen::Matrix3d R_level = gravity_aligned_rotation(f_inI);
  const Eigen::Vector3d axis = std::abs(f_inI.normalized().x()) > 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  const double dpsi = heading(R_heading, axis) - heading(R_level, axis);
  return Eigen::AngleAxisd(dpsi, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_level;
}

std::optional<InitialState> MotionInitializer::try_initialize(const std::deque<ImuMeasurement>& samples) const {
  if (!config_.enabled || samples.size() < 20) return std::nullopt;
  const double t_end = samples.back().t;
  if (t_end - samples.front().t < config_.window_s) return std::nullopt;
  int n = 0;
  const Eigen::Vector3d f_inI = rotated_mean_specific_force(samples, t_end - config_.window_s, t_end, Eigen::Vector3d::Zero(), &n);
  if (n < 10 || f_inI.norm() < 0.5 * kGravity) return std::nullopt;  // free fall or garbage: no gravity to align to
  InitialState init;
  init.time = t_end;
  init.imu.R_ItoG = gravity_aligned_rotation(f_inI);
  init.P.setZero();
  // Tilt error: the window's mean acceleration over g, plus the static floor.
  const double sigma_tilt = std::hypot(config_.sigma_mean_accel / kGravity, base_.sigma_roll_pitch);
  init.P.block<3, 3>(kImuTheta, kImuTheta) = attitude_covariance(init.imu.R_ItoG, sigma_tilt, base_.sigma_yaw);
  init.P.block<3, 3>(kImuBg, kImuBg).diagonal().setConstant(base_.sigma_gyro_bias * base_.sigma_gyro_bias);
  init.P.block<3, 3>(kImuVel, kImuVel).diagonal().setConstant(config_.sigma_velocity * config_.sigma_velocity);
  init.P.block<3, 3>(kImuBa, kImuBa).diagonal().setConstant(base_.sigma_accel_bias * base_.sigma_accel_bias);
  init.P.block<3, 3>(kImuPos, kImuPos).diagonal().setConstant(base_.sigma_position * base_.sigma_position);
  return init;
}

std::optional<InitialState> MotionInitializer::try_recover(const std::deque<ImuMeasurement>& samples,
                                                           const RecoverySeed& seed) const {
  if (samples.size() < 5) return std::nullopt;
  const double t_first = samples.front().t;
  const double t_end = samples.back().t;
  if (t_end - t_first < config_.recovery_window_s) return std::nullopt;
  int n = 0;
  const Eigen::Vector3d f_inI = rotated_mean_specific_force(samples, t_first, t_end, seed.imu.b_g, &n);
  if (n < 5 || f_inI.norm() < 0.5 * kGravity) return std::nullopt;
  const double gap = t_end - seed.time;  // the silence and the window after it
  // Constant rate and velocity over the gap; the window's own rotation comes from the gyro.
  const Eigen::Matrix3d R_extrapolated = seed.imu.R_ItoG * so3::exp(seed.w_IinI * gap);
  InitialState init;
  init.time = t_end;
  init.imu = seed.imu;
  init.imu.R_ItoG = with_heading_of(f_inI, R_extrapolated);
  init.imu.p_IinG = seed.imu.p_IinG + seed.imu.v_IinG * gap;
  init.P.setZero();
  // Growth of the seed's uncertainty over the gap: unknown acceleration a (sigma_mean_accel)
  // and angular acceleration (sigma_angular_accel) acting for `gap` seconds.
  const double sa = config_.sigma_mean_accel, sw = config_.sigma_angular_accel;
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Pvv = seed.P.block<3, 3>(kImuVel, kImuVel);
  init.P.block<3, 3>(kImuVel, kImuVel) = Pvv + I3 * std::pow(sa * gap, 2);
  init.P.block<3, 3>(kImuPos, kImuPos) =
      seed.P.block<3, 3>(kImuPos, kImuPos) + Pvv * gap * gap + I3 * std::pow(0.5 * sa * gap * gap, 2);
  const double sigma_yaw = std::sqrt(seed.P.block<3, 3>(kImuTheta, kImuTheta).trace() / 3.0 +
                                     std::pow(0.5 * sw * gap * gap, 2) +
                                     seed.P.block<3, 3>(kImuBg, kImuBg).trace() / 3.0 * gap * gap);
  const double sigma_tilt = std::hypot(sa / kGravity, base_.sigma_roll_pitch);
  init.P.block<3, 3>(kImuTheta, kImuTheta) = attitude_covariance(init.imu.R_ItoG, sigma_tilt, sigma_yaw);
  init.P.block<3, 3>(kImuBg, kImuBg) = seed.P.block<3, 3>(kImuBg, kImuBg);
  init.P.block<3, 3>(kImuBa, kImuBa) = seed.P.block<3, 3>(kImuBa, kImuBa);
  return init;
}

}  // namespace licd::estimator
