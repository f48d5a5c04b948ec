// Static initialization and zero-velocity updates on synthesized IMU data (no ground truth
// is passed to the estimator: the tests compare its output with the simulated truth).
#include <random>

#include <gtest/gtest.h>

#include "licd/core/conventions.hpp"
#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/estimator/static_initializer.hpp"
#include "licd/core/estimator/zero_velocity.hpp"
#include "licd/core/so3.hpp"

namespace licd::estimator {
namespace {

// IMU at rest with attitude R_ItoG and biases, white noise, then (from t_motion) shaken.
std::deque<ImuMeasurement> synth(const Eigen::Matrix3d& R_ItoG, const Eigen::Vector3d& b_g,
                                 double t_motion, double t_end, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::deque<ImuMeasurement> out;
  const Eigen::Vector3d f_inI = R_ItoG.transpose() * Eigen::Vector3d(0, 0, kGravity);
  for (double t = 0.0; t <= t_end; t += 0.005) {
    ImuMeasurement m;
    m.t = t;
    m.w_m = b_g + 2e-3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    m.a_m = f_inI + 0.02 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    if (t >= t_motion) m.a_m += Eigen::Vector3d(1.0 * std::sin(20 * t), 0.5, 0.8 * std::cos(15 * t));
    out.push_back(m);
  }
  return out;
}

TEST(StaticInit, RecoversGravityDirectionAndGyroBiasAtMotionOnset) {
  std::mt19937 rng(31);
  const Eigen::Matrix3d R_true = so3::exp(Eigen::Vector3d(0.2, -0.15, 1.0));
  const Eigen::Vector3d b_g(0.01, -0.02, 0.005);
  StaticInitConfig cfg;
  cfg.wait_for_motion = true;
  StaticInitializer init(cfg);
  std::deque<ImuMeasurement> buf;
  std::optional<InitialState> result;
  for (const ImuMeasurement& m : synth(R_true, b_g, 3.0, 5.0, rng)) {
    buf.push_back(m);
    if (!result) {
      result = init.try_initialize(buf);
      if (result) {
        EXPECT_GT(m.t, 3.0);  // not before the motion starts
      }
    }
  }
  ASSERT_TRUE(result.has_value());
  // The still window ends where the excited window begins, within one window of the onset.
  EXPECT_GE(result->time, 3.0 - cfg.window_s);
  EXPECT_LE(result->time, 3.0);
  // Gravity direction: R_ItoG maps the measured up direction to +z.
  const Eigen::Vector3d up_true_inI = R_true.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_est_inI = result->imu.R_ItoG.transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, up_true_inI.dot(up_est_inI))), 2e-3);
  EXPECT_LT((result->imu.b_g - b_g).norm(), 1e-3);
  EXPECT_TRUE(result->imu.v_IinG.isZero());
  EXPECT_TRUE(result->P.allFinite());
  EXPECT_GT(result->P.determinant(), 0.0);
}

TEST(StaticInit, NeverInitializesWithoutAStillWindow) {
  std::mt19937 rng(32);
  StaticInitConfig cfg;
  cfg.wait_for_motion = true;
  StaticInitializer init(cfg);
  std::deque<ImuMeasurement> buf;
  for (const ImuMeasurement& m : synth(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), 0.0,
                                       4.0, rng)) {
    buf.push_back(m);
    ASSERT_FALSE(init.try_initialize(buf).has_value()) << m.t;
  }
}

TEST(StaticInit, WithoutWaitingInitializesOnceStill) {
  std::mt19937 rng(33);
  StaticInitConfig cfg;
  cfg.wait_for_motion = false;
  StaticInitializer init(cfg);
  std::deque<ImuMeasurement> buf;
  for (const ImuMeasurement& m :
       synth(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), 10.0, 1.2, rng)) {
    buf.push_back(m);
  }
  const auto result = init.try_initialize(buf);
  ASSERT_TRUE(result.has_value());
  EXPECT_LT(so3::log(result->imu.R_ItoG).norm(), 3e-3);
}

TEST(ZeroVelocity, UpdateDrivesVelocityToZeroAndEstimatesGyroBias) {
  State s;
  s.P.setIdentity();
  s.P *= 0.01;
  s.imu.v_IinG = Eigen::Vector3d(0.05, -0.03, 0.02);
  ImuWindowStats stats;
  stats.count = 100;
  stats.mean_w = Eigen::Vector3d(0.01, 0.0, -0.01);
  const LinearizedMeasurement m = zero_velocity_measurement(s, stats, 0.005, 1e-3);
  ASSERT_TRUE(passes_chi2(s, m));
  ekf_update(s, m);
  EXPECT_LT(s.imu.v_IinG.norm(), 0.01);
  EXPECT_LT((s.imu.b_g - stats.mean_w).norm(), 1e-3);
  // A fast-moving estimate is not clamped by a stillness pseudo-measurement.
  State moving = s;
  moving.P.setIdentity();
  moving.P *= 1e-6;
  moving.imu.v_IinG = Eigen::Vector3d(1.0, 0, 0);
  EXPECT_FALSE(passes_chi2(moving, zero_velocity_measurement(moving, stats, 0.005, 1e-3)));
}

}  // namespace
}  // namespace licd::estimator
