// The health monitors and state machine (daemon/include/licd/daemon/health.hpp) on synthetic
// inputs: each monitor raises its finding at its threshold and not below it, and the state
// machine's transitions follow docs/health.md.
#include <gtest/gtest.h>

#include <vector>

#include "licd/daemon/health.hpp"
#include "licd/daemon/pose_datagram.hpp"

namespace licd::daemon {
namespace {

const Eigen::Matrix3d kSmallP = 1e-4 * Eigen::Matrix3d::Identity();

void nominal_state(FilterHealthMonitor& m, double t) {
  m.on_state(t, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kSmallP);
}

TEST(RejectionRate, CountsOnlyTheWindow) {
  RejectionRate r(2.0);
  r.add(0.0, 10, 10);
  r.add(1.0, 10, 0);
  EXPECT_DOUBLE_EQ(*r.rate(1.0, 1), 0.5);
  EXPECT_FALSE(r.rate(1.0, 21).has_value());  // too few candidates to judge
  r.add(2.5, 10, 0);                           // the first entry has left the window
  EXPECT_DOUBLE_EQ(*r.rate(2.5, 1), 0.0);
}

TEST(FilterHealthMonitor, NominalFilterHasNoFinding) {
  FilterHealthMonitor m{HealthLimits{}};
  nominal_state(m, 1.0);
  m.on_update(kSensorLidar, 1.0, 50, 5);
  m.on_frame(1.0, 80);
  EXPECT_FALSE(m.finding(1.0).any());
}

TEST(FilterHealthMonitor, ChiSquareRejectionsDegradeTheirSensor) {
  HealthLimits limits;
  FilterHealthMonitor m(limits);
  nominal_state(m, 0.0);
  for (int i = 0; i < 10; ++i) m.on_update(kSensorCamera, 0.1 * i, 10, 5);  // 50 %: below 60 %
  EXPECT_FALSE(m.finding(1.0).any());
  for (int i = 10; i < 30; ++i) m.on_update(kSensorCamera, 0.1 * i, 10, 9);
  const Finding f = m.finding(3.0);
  EXPECT_EQ(f.severity, TrackingStatus::kDegraded);
  EXPECT_EQ(f.cause, HealthCause::kChi2Rejections);
  EXPECT_EQ(f.sensors, kSensorCamera);
}

TEST(FilterHealthMonitor, PhysicalBoundsAndCovarianceGrowth) {
  HealthLimits limits;
  FilterHealthMonitor m(limits);
  m.on_state(0, Eigen::Vector3d(limits.max_speed_mps + 1, 0, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kSmallP);
  EXPECT_EQ(m.finding(0).severity, TrackingStatus::kLost);
  EXPECT_EQ(m.finding(0).cause, HealthCause::kVelocityBound);
  m.on_state(0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, limits.max_accel_bias * 1.5), Eigen::Vector3d::Zero(), kSmallP);
  EXPECT_EQ(m.finding(0).cause, HealthCause::kBiasBound);
  const double s = limits.max_position_sigma_m * 1.5;
  m.on_state(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), s * s * Eigen::Matrix3d::Identity());
  EXPECT_EQ(m.finding(0).severity, TrackingStatus::kDegraded);
  EXPECT_EQ(m.finding(0).cause, HealthCause::kCovarianceGrowth);
  const double l = limits.lost_position_sigma_m * 1.5;
  m.on_state(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), l * l * Eigen::Matrix3d::Identity());
  EXPECT_EQ(m.finding(0).severity, TrackingStatus::kLost);
  nominal_state(m, 0);
  EXPECT_FALSE(m.finding(0).any());
}

TEST(FilterHealthMonitor, FeatureStarvationAfterItsDuration) {
  HealthLimits limits;
  FilterHealthMonitor m(limits);
  nominal_state(m, 0);
  for (int i = 0; i <= 20; ++i) m.on_frame(0.05 * i, limits.min_features - 1);  // 1.0 s starved
  EXPECT_EQ(m.finding(1.0).cause, HealthCause::kFeatureStarvation);
  EXPECT_FALSE(m.finding(0.5).any());  // not yet at half the duration
  m.on_frame(1.05, limits.min_features);
  EXPECT_FALSE(m.finding(1.05).any());
}

TEST(FilterHealthMonitor, DegeneracyNamesTheDirectionAndIsHeld) {
  HealthLimits limits;
  FilterHealthMonitor m(limits);
  nominal_state(m, 0);
  const std::vector<Eigen::Vector3d> corridor = {Eigen::Vector3d(-1, 0.01, 0).normalized()};
  m.on_lidar_degeneracy(5.0, corridor);
  const Finding f = m.finding(5.5);
  EXPECT_EQ(f.cause, HealthCause::kDegenerate);
  EXPECT_EQ(f.sensors, kSensorLidar);
  EXPECT_EQ(f.unconstrained_count, 1);
  EXPECT_NEAR(f.unconstrained_inG[0], 1.0, 1e-3);  // one sign: largest component positive
  EXPECT_FALSE(m.finding(5.0 + limits.fault_hold_s + 0.1).any());
}

TEST(SweepOrderMonitor, RejectsDuplicatesAndOlderInterleavedSweeps) {
  SweepOrderMonitor m;
  EXPECT_TRUE(m.accept(0.0, 0.1));
  EXPECT_FALSE(m.accept(0.0, 0.1));   // duplicate
  EXPECT_TRUE(m.accept(0.1, 0.1));
  EXPECT_FALSE(m.accept(-4.9, 0.1));  // a copy 5 s behind
  EXPECT_FALSE(m.accept(0.12, 0.1));  // a second sensor, out of phase
  EXPECT_TRUE(m.accept(0.2, 0.1));
  EXPECT_EQ(m.rejected(), 3u);
}

TEST(ImageMonitor, FrozenAfterRepeatsDarkAtOnce) {
  HealthLimits limits;
  ImageMonitor m(limits);
  std::vector<std::uint8_t> img(64 * 48);
  for (std::size_t i = 0; i < img.size(); ++i) img[i] = static_cast<std::uint8_t>(40 + (i * 7) % 150);
  EXPECT_EQ(m.observe(img, 64, 48, 64), ImageVerdict::kOk);
  EXPECT_EQ(m.observe(img, 64, 48, 64), ImageVerdict::kOk);      // two alike: not yet frozen
  EXPECT_EQ(m.observe(img, 64, 48, 64), ImageVerdict::kFrozen);  // frozen_frames = 3
  img[0] ^= 1;  // sensor noise: a live image
  EXPECT_EQ(m.observe(img, 64, 48, 64), ImageVerdict::kOk);
  std::vector<std::uint8_t> dark(64 * 48, 3);
  EXPECT_EQ(m.observe(dark, 64, 48, 64), ImageVerdict::kDark);
}

HealthInputs tracking_inputs(double t) {
  HealthInputs in;
  in.t = t;
  in.initialized = true;
  in.enabled = kSensorImu | kSensorLidar | kSensorCamera;
  in.alive = in.enabled;
  in.contributing = in.enabled;
  return in;
}

TEST(HealthStateMachine, InitializingThenTracking) {
  HealthStateMachine sm{HealthLimits{}};
  HealthInputs in = tracking_inputs(0);
  in.initialized = false;
  EXPECT_EQ(sm.update(in).state, TrackingStatus::kInitializing);
  EXPECT_EQ(sm.update(tracking_inputs(0.1)).state, TrackingStatus::kTracking);
}

TEST(HealthStateMachine, SilentSensorDegradesNamingIt) {
  HealthStateMachine sm{HealthLimits{}};
  HealthInputs in = tracking_inputs(1);
  in.alive = kSensorImu | kSensorCamera;
  const Health h = sm.update(in);
  EXPECT_EQ(h.state, TrackingStatus::kDegraded);
  EXPECT_EQ(h.cause, HealthCause::kSensorSilent);
  EXPECT_EQ(h.cause_sensors, kSensorLidar);
  in.alive = kSensorLidar | kSensorCamera;  // the IMU silent: nothing propagates
  EXPECT_EQ(sm.update(in).state, TrackingStatus::kLost);
}

TEST(HealthStateMachine, ImuOnlyBeyondTheTimeout) {
  HealthLimits limits;
  HealthStateMachine sm(limits);
  HealthInputs in = tracking_inputs(10);
  in.contributing = kSensorImu;
  EXPECT_EQ(sm.update(in).state, TrackingStatus::kTracking);  // not yet
  in.t = 10 + limits.imu_only_timeout_s;
  const Health h = sm.update(in);
  EXPECT_EQ(h.state, TrackingStatus::kDegraded);
  EXPECT_EQ(h.cause, HealthCause::kImuOnly);
  EXPECT_EQ(h.cause_sensors, kSensorLidar | kSensorCamera);
  in.contributing = kSensorImu | kSensorLidar;
  EXPECT_EQ(sm.update(in).state, TrackingStatus::kTracking);
}

TEST(HealthStateMachine, ResetGivesRecoveringUntilTheHold) {
  HealthLimits limits;
  HealthStateMachine sm(limits);
  HealthInputs in = tracking_inputs(1);
  EXPECT_EQ(sm.update(in).state, TrackingStatus::kTracking);
  in.reset_counter = 1;
  in.reset_cause = HealthCause::kSensorSilent;
  in.initialized = false;
  in.t = 3;
  Health h = sm.update(in);
  EXPECT_EQ(h.state, TrackingStatus::kRecovering);
  EXPECT_EQ(h.cause, HealthCause::kSensorSilent);
  in.initialized = true;
  in.t = 3.5;
  EXPECT_EQ(sm.update(in).state, TrackingStatus::kRecovering);
  in.t = 3.5 + limits.recovery_hold_s;
  EXPECT_EQ(sm.update(in).state, TrackingStatus::kTracking);
}

TEST(HealthStateMachine, FilterFindingsAndTheirPrecedence) {
  HealthStateMachine sm{HealthLimits{}};
  HealthInputs in = tracking_inputs(1);
  in.filter.severity = TrackingStatus::kDegraded;
  in.filter.cause = HealthCause::kLidarExcessRate;
  in.filter.sensors = kSensorLidar;
  Health h = sm.update(in);
  EXPECT_EQ(h.state, TrackingStatus::kDegraded);
  EXPECT_EQ(h.cause, HealthCause::kLidarExcessRate);
  in.filter.severity = TrackingStatus::kLost;
  in.filter.cause = HealthCause::kVelocityBound;
  EXPECT_EQ(sm.update(in).state, TrackingStatus::kLost);
  in.finite = false;
  EXPECT_EQ(sm.update(in).cause, HealthCause::kNonFinite);
}

TEST(HealthStateMachine, LidarDegeneracyDegradesOnlyWithoutTheCamera) {
  HealthStateMachine sm{HealthLimits{}};
  HealthInputs in = tracking_inputs(1);
  in.filter.severity = TrackingStatus::kDegraded;
  in.filter.cause = HealthCause::kDegenerate;
  in.filter.sensors = kSensorLidar;
  in.filter.unconstrained_count = 1;
  in.filter.unconstrained_inG = {1, 0, 0};
  EXPECT_EQ(sm.update(in).state, TrackingStatus::kTracking);  // the camera measures the axis
  in.enabled = in.alive = in.contributing = kSensorImu | kSensorLidar;
  const Health h = sm.update(in);
  EXPECT_EQ(h.state, TrackingStatus::kDegraded);
  EXPECT_EQ(h.cause, HealthCause::kDegenerate);
  EXPECT_EQ(h.unconstrained_count, 1);
  EXPECT_FLOAT_EQ(h.unconstrained_inG[0], 1.0f);
}

TEST(HealthJournal, OneLinePerChange) {
  HealthJournal j;
  Health h;
  h.state = TrackingStatus::kTracking;
  h.cause = HealthCause::kNone;
  ASSERT_TRUE(j.observe(h).has_value());
  EXPECT_FALSE(j.observe(h).has_value());
  h.state = TrackingStatus::kDegraded;
  h.cause = HealthCause::kLidarExcessRate;
  h.cause_sensors = kSensorLidar;
  const auto line = j.observe(h);
  ASSERT_TRUE(line.has_value());
  EXPECT_EQ(*line, "health: tracking -> degraded: lidar lidar_excess_rate");
  h.unconstrained_inG = {0.1f, 0.2f, 0.3f};  // the direction alone is no change
  EXPECT_FALSE(j.observe(h).has_value());
}

}  // namespace
}  // namespace licd::daemon
