// Initialization in motion and recovery after an IMU gap, on exactly synthesized IMU data of a
// smooth analytic motion (plus white noise). The estimator never sees the truth: the tests
// compare its output with it, in units of the covariance it reports.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "analytic_trajectory.hpp"
#include "licd/core/estimator/estimator.hpp"
#include "licd/core/estimator/motion_initializer.hpp"
#include "licd/core/so3.hpp"

namespace licd::estimator {
namespace {

using test::AnalyticTrajectory;

ImuMeasurement measure(const AnalyticTrajectory& traj, double t, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  ImuMeasurement m;
  m.t = t;
  m.w_m = traj.w_inI(t) + 2e-3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  m.a_m = traj.a_m(t) + 0.02 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  return m;
}

std::deque<ImuMeasurement> samples(const AnalyticTrajectory& traj, double t0, double t1, std::mt19937& rng) {
  std::deque<ImuMeasurement> out;
  for (int k = 0; t0 + 0.005 * k <= t1 + 1e-9; ++k) out.push_back(measure(traj, t0 + 0.005 * k, rng));
  return out;
}

double tilt_error(const Eigen::Matrix3d& R_est, const Eigen::Matrix3d& R_true) {
  const Eigen::Vector3d up_est = R_est.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = R_true.transpose() * Eigen::Vector3d::UnitZ();
  return std::acos(std::min(1.0, up_est.dot(up_true)));
}

TEST(MotionInit, GravityDirectionInMotionWithinTheStatedUncertainty) {
  const AnalyticTrajectory traj;
  const MotionInitConfig cfg;
  const MotionInitializer init(StaticInitConfig{}, cfg);
  for (const double t_start : {2.0, 7.0, 13.0}) {
    std::mt19937 rng(static_cast<unsigned>(t_start * 10));
    std::deque<ImuMeasurement> buf;
    std::optional<InitialState> result;
    for (const ImuMeasurement& m : samples(traj, t_start, t_start + 2.0, rng)) {
      buf.push_back(m);
      if (!result) result = init.try_initialize(buf);
    }
    ASSERT_TRUE(result.has_value());
    EXPECT_NEAR(result->time, t_start + cfg.window_s, 0.006);  // as soon as one window is there
    const double sigma_tilt = std::sqrt(result->P(kImuTheta, kImuTheta) + result->P(kImuTheta + 1, kImuTheta + 1) +
                                        result->P(kImuTheta + 2, kImuTheta + 2));
    const double err = tilt_error(result->imu.R_ItoG, traj.R_ItoG(result->time));
    EXPECT_LT(err, 3.0 * sigma_tilt) << t_start;
    EXPECT_GT(err, 1e-4) << "a moving start is not exact; the test would not see a wrong covariance";
    // Velocity unknown: zero with a prior wide enough for the true one.
    const Eigen::Vector3d v_true = traj.v_IinG(result->time);
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(v_true(i)), 3.0 * std::sqrt(result->P(kImuVel + i, kImuVel + i)));
    EXPECT_GT(result->P.determinant(), 0.0);
  }
}

TEST(MotionInit, RotatedMeanSpecificForceUndoesTheWindowsRotation) {
  // Rotating at constant rate, no acceleration: the rotated mean is gravity in the last frame,
  // the plain mean is not.
  std::deque<ImuMeasurement> buf;
  const Eigen::Vector3d w(0.0, 0.8, 0.3);
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.005 * k;
    ImuMeasurement m;
    m.t = t;
    m.w_m = w;
    m.a_m = so3::exp(w * t).transpose() * Eigen::Vector3d(0, 0, kGravity);
    buf.push_back(m);
  }
  const Eigen::Vector3d f_end = so3::exp(w * 1.0).transpose() * Eigen::Vector3d(0, 0, kGravity);
  int n = 0;
  const Eigen::Vector3d f = rotated_mean_specific_force(buf, 0.0, 1.0, Eigen::Vector3d::Zero(), &n);
  EXPECT_EQ(n, 201);
  EXPECT_LT((f - f_end).norm(), 1e-3);
  Eigen::Vector3d plain = Eigen::Vector3d::Zero();
  for (const auto& m : buf) plain += m.a_m / 201.0;
  EXPECT_GT((plain - f_end).norm(), 1.0);
}

TEST(MotionInit, RecoveryExtrapolatesTheSeedAcrossTheGapWithinItsCovariance) {
  const AnalyticTrajectory traj;
  const MotionInitConfig cfg;
  const MotionInitializer init(StaticInitConfig{}, cfg);
  for (const double t_gap : {4.0, 9.0, 15.0}) {
    std::mt19937 rng(static_cast<unsigned>(t_gap));
    RecoverySeed seed;
    seed.time = t_gap;
    seed.imu.R_ItoG = traj.R_ItoG(t_gap);
    seed.imu.p_IinG = traj.p_IinG(t_gap) + Eigen::Vector3d(0.01, -0.01, 0.005);
    seed.imu.v_IinG = traj.v_IinG(t_gap);
    seed.P = Eigen::Matrix<double, 15, 15>::Identity() * 1e-4;
    seed.w_IinI = traj.w_inI(t_gap);
    const double t_back = t_gap + 1.0;  // IMU silent for 1 s
    std::deque<ImuMeasurement> buf;
    std::optional<InitialState> result;
    for (const ImuMeasurement& m : samples(traj, t_back, t_back + 0.5, rng)) {
      buf.push_back(m);
      if (!result) result = init.try_recover(buf, seed);
    }
    ASSERT_TRUE(result.has_value());
    EXPECT_NEAR(result->time, t_back + cfg.recovery_window_s, 0.006);
    const double t = result->time;
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(std::abs(result->imu.p_IinG(i) - traj.p_IinG(t)(i)), 3.0 * std::sqrt(result->P(kImuPos + i, kImuPos + i)))
          << t_gap;
      EXPECT_LT(std::abs(result->imu.v_IinG(i) - traj.v_IinG(t)(i)), 3.0 * std::sqrt(result->P(kImuVel + i, kImuVel + i)))
          << t_gap;
    }
    // Orientation error, in I (right perturbation), against its covariance: Mahalanobis.
    const Eigen::Vector3d dtheta = so3::log(traj.R_ItoG(t).transpose() * result->imu.R_ItoG);
    const Eigen::Matrix3d P_theta = result->P.block<3, 3>(kImuTheta, kImuTheta);
    EXPECT_LT(dtheta.dot(P_theta.ldlt().solve(dtheta)), 14.2) << t_gap;  // chi2(3) 99.7 %
    // The world frame is the seed's: the position is near the truth, not a new origin.
    EXPECT_GT(traj.p_IinG(t).norm(), 0.3);
  }
}

ImuSample imu_sample(const AnalyticTrajectory& traj, double t, std::mt19937& rng) {
  const ImuMeasurement m = measure(traj, t, rng);
  ImuSample s;
  s.stamp.host_ns = seconds_to_nanoseconds(t);
  s.stamp.sensor_ns = s.stamp.arrival_ns = s.stamp.host_ns;
  s.w_m = m.w_m;
  s.a_m = m.a_m;
  return s;
}

TEST(EstimatorRestart, AnImuGapRestartsInMotionContinuingTheWorldFrame) {
  EstimatorConfig config;
  config.camera.enabled = false;
  config.lidar.enabled = false;
  Estimator est(config);
  const AnalyticTrajectory traj;
  std::mt19937 rng(5);
  std::optional<double> first_pose_t;
  for (double t = 1.0; t < 3.0; t += 0.005) {
    est.feed_imu(imu_sample(traj, t, rng));
    if (est.initialized() && !first_pose_t) first_pose_t = t;
  }
  ASSERT_TRUE(first_pose_t.has_value()) << "never initialized in motion";
  EXPECT_LE(*first_pose_t - 1.0, 1.01);  // one motion window
  const std::optional<PoseEstimate> before = est.imu_rate_pose();
  ASSERT_TRUE(before.has_value());
  EXPECT_EQ(est.reset_count(), 0U);
  // 1 s without IMU, then the samples again.
  std::optional<PoseEstimate> after;
  double t_after = 0.0;
  for (double t = 4.0; t < 5.0; t += 0.005) {
    const FeedResult r = est.feed_imu(imu_sample(traj, t, rng));
    if (!after && !r.updates.empty()) {
      after = r.updates.front();
      t_after = t;
    }
  }
  EXPECT_EQ(est.reset_count(), 1U);
  EXPECT_EQ(est.diagnostic_count(Diagnostic::kRestarted), 1U);
  ASSERT_TRUE(after.has_value());
  EXPECT_LE(t_after - 4.0, config.motion_init.recovery_window_s + 0.01);  // poses again within 1 s
  // Continuous with the last good pose: the jump beyond the constant-velocity extrapolation
  // is within 3 sigma of the uncertainty reported after recovery.
  const Eigen::Vector3d predicted = before->p_IinG + before->v_IinG * (after->t - before->t);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(after->p_IinG(i) - predicted(i)), 3.0 * std::sqrt(after->covariance(3 + i, 3 + i))) << i;
  }
  EXPECT_GT((after->p_IinG - Eigen::Vector3d::Zero()).norm(), 0.1) << "the world frame was not restarted at the origin";
  // An explicit reset (a divergence seen by the health monitors) restarts too.
  est.restart();
  EXPECT_FALSE(est.initialized());
  EXPECT_EQ(est.reset_count(), 2U);
  for (double t = 5.0; t < 5.5; t += 0.005) est.feed_imu(imu_sample(traj, t, rng));
  EXPECT_TRUE(est.initialized());
  ASSERT_TRUE(est.latest().has_value());
  EXPECT_LT((est.latest()->p_IinG - after->p_IinG).norm(), 5.0);
}

}  // namespace
}  // namespace licd::estimator
