#pragma once
// A small synthetic visual-inertial world for end-to-end estimator tests: a room with point
// landmarks on its walls, a trajectory that rests and then moves smoothly, noisy IMU samples
// drawn with the configured densities, and camera frames of the visible landmarks.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "licd/core/conventions.hpp"
#include "licd/core/estimator/estimator.hpp"
#include "licd/core/so3.hpp"

namespace licd::estimator::test {

struct SyntheticWorld {
  double t_still = 2.0;  // s at rest before the motion starts
  double t_stop = 1e9;   // s, the motion slows down smoothly to a standstill after this
  Eigen::Matrix3d R_CtoI;
  Eigen::Vector3d p_IinC{0.02, -0.01, 0.05};
  double dt_CtoI = 0.0;  // true time offset
  double focal = 458.0;
  std::vector<Eigen::Vector3d> landmarks;
  std::vector<int> generation;  // track generation per landmark: a lost track restarts with a new id
  double track_loss_probability = 0.1;  // per frame, as a KLT tracker loses features
  // Frame-to-frame KLT drift: each track's pixel offset is a random walk with this step per
  // frame and axis (px), restarting at zero with a new track.
  double drift_px_per_frame = 0.0;
  std::vector<Eigen::Vector2d> drift;  // current offset per landmark, px

  explicit SyntheticWorld(std::mt19937& rng, int n_landmarks = 400) {
    R_CtoI << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int j = 0; j < n_landmarks; ++j) {
      const double s = -6.0 + 12.0 * u(rng), z = -1.0 + 4.0 * u(rng);
      switch (j % 4) {
        case 0: landmarks.emplace_back(6.0, s, z); break;
        case 1: landmarks.emplace_back(-6.0, s, z); break;
        case 2: landmarks.emplace_back(s, 6.0, z); break;
        default: landmarks.emplace_back(s, -6.0, z); break;
      }
    }
    generation.assign(landmarks.size(), 0);
    drift.assign(landmarks.size(), Eigen::Vector2d::Zero());
  }

  // Motion time: t until t_stop, then slowing down (d/dt = exp(-s^2/2)) to a halt.
  double motion_time(double t) const {
    if (t <= t_stop) return t;
    return t_stop + std::sqrt(M_PI / 2.0) * std::erf((t - t_stop) / std::sqrt(2.0));
  }
  // Smooth blend from rest into motion (C-infinity at t_still).
  double blend(double t) const {
    const double tau = t - t_still;
    return tau <= 0.0 ? 0.0 : 1.0 - std::exp(-tau * tau / 2.0);
  }
  Eigen::Vector3d p_IinG(double t_real) const {
    const double t = motion_time(t_real);
    const double tau = std::max(0.0, t - t_still), b = blend(t);
    return b * Eigen::Vector3d(1.5 * std::sin(0.6 * tau), 1.2 * (1.0 - std::cos(0.5 * tau)),
                               0.3 * std::sin(0.9 * tau));
  }
  Eigen::Matrix3d R_ItoG(double t_real) const {
    const double t = motion_time(t_real);
    const double tau = std::max(0.0, t - t_still), b = blend(t);
    return so3::exp(Eigen::Vector3d(0, 0, b * (0.35 * tau + 0.4 * std::sin(0.8 * tau)))) *
           so3::exp(Eigen::Vector3d(0, b * 0.15 * std::sin(1.1 * tau), 0)) *
           so3::exp(Eigen::Vector3d(b * 0.1 * std::sin(1.3 * tau), 0, 0));
  }
  Eigen::Vector3d w_inI(double t) const {
    const double h = 1e-5;
    return so3::log(R_ItoG(t - h).transpose() * R_ItoG(t + h)) / (2.0 * h);
  }
  Eigen::Vector3d a_IinG(double t) const {
    const double h = 1e-3;
    return (p_IinG(t + h) - 2.0 * p_IinG(t) + p_IinG(t - h)) / (h * h);
  }

  ImuSample imu(double t, const ImuNoise& noise, double rate_hz, std::mt19937& rng,
                const Eigen::Vector3d& b_g, const Eigen::Vector3d& b_a) const {
    std::normal_distribution<double> n(0.0, 1.0);
    const double sq = std::sqrt(rate_hz);
    ImuSample s;
    s.stamp.host_ns = seconds_to_nanoseconds(t);
    s.w_m = w_inI(t) + b_g + noise.gyro_noise_density * sq * Eigen::Vector3d(n(rng), n(rng), n(rng));
    s.a_m = R_ItoG(t).transpose() * (a_IinG(t) - Eigen::Vector3d(0, 0, -kGravity)) + b_a +
            noise.accel_noise_density * sq * Eigen::Vector3d(n(rng), n(rng), n(rng));
    return s;
  }

  // Frame at camera time t_cam; the true pose is the IMU pose at t_cam + dt_CtoI.
  FeatureFrame frame(double t_cam, double pixel_sigma, std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    FeatureFrame f;
    f.t_cam = t_cam;
    const double t = t_cam + dt_CtoI;
    const Eigen::Matrix3d R_GtoC = R_CtoI.transpose() * R_ItoG(t).transpose();
    const Eigen::Vector3d p_IinG_t = p_IinG(t);
    for (std::size_t j = 0; j < landmarks.size(); ++j) {
      const Eigen::Vector3d p_FinC = R_GtoC * (landmarks[j] - p_IinG_t) + p_IinC;
      if (p_FinC.z() < 0.5) continue;
      const Eigen::Vector2d uv = p_FinC.head<2>() / p_FinC.z();
      if (std::abs(uv.x() * focal) > 376.0 || std::abs(uv.y() * focal) > 240.0) continue;
      if (u(rng) < track_loss_probability) {
        ++generation[j];
        drift[j].setZero();
      } else if (drift_px_per_frame > 0.0) {
        drift[j] += drift_px_per_frame * Eigen::Vector2d(n(rng), n(rng));
      }
      const TrackId id = static_cast<TrackId>(j) * 100000u + static_cast<TrackId>(generation[j]);
      const Eigen::Vector2d noise_px = Eigen::Vector2d(n(rng), n(rng)) * pixel_sigma + drift[j];
      f.features.emplace_back(id, uv + noise_px / focal);
    }
    return f;
  }
};

}  // namespace licd::estimator::test
