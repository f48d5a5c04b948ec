#include <gtest/gtest.h>

#include "licd/core/so3.hpp"
#include "licd/daemon/mavlink_odometry.hpp"
#include "licd/daemon/pose_datagram.hpp"
#include "pose_fixtures.hpp"

namespace licd::daemon {
namespace {

PoseRecord pose_with(const Eigen::Quaterniond& q_ItoG, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  PoseRecord r = test::sample_pose();
  set_q_ItoG(r, q_ItoG);
  r.p_IinG = {p.x(), p.y(), p.z()};
  r.v_IinG = {v.x(), v.y(), v.z()};
  return r;
}

TEST(MavlinkCrc, MatchesTheMcrf4xxCheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(mavlink_crc({reinterpret_cast<const std::uint8_t*>(check.data()), check.size()}), 0x6F91);
}

TEST(MavlinkOdometry, PositionAndHeadingGoToFrdFrames) {
  // Facing +y of G (90 deg to the left of the initial heading) at (1, 2, 3), driving forward.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const auto m = odometry_from_pose(pose_with(q, {1, 2, 3}, {0, 5, 0}));
  EXPECT_FLOAT_EQ(m.x, 1);
  EXPECT_FLOAT_EQ(m.y, -2);  // left in G is negative y (right) in LOCAL_FRD
  EXPECT_FLOAT_EQ(m.z, -3);  // up is negative z (down)
  const Eigen::Quaterniond q_frd(m.q[0], m.q[1], m.q[2], m.q[3]);
  const Eigen::Vector3d rpy = euler_zyx(q_frd.toRotationMatrix());
  EXPECT_NEAR(rpy.z(), -M_PI / 2, 1e-6);  // a left turn is a negative yaw in FRD
  EXPECT_NEAR(rpy.x(), 0, 1e-6);
  EXPECT_NEAR(rpy.y(), 0, 1e-6);
  EXPECT_NEAR(m.vx, 5, 1e-5);  // body frame: all forward
  EXPECT_NEAR(m.vy, 0, 1e-5);
  EXPECT_NEAR(m.vz, 0, 1e-5);
  EXPECT_EQ(m.frame_id, kMavFrameLocalFrd);
  EXPECT_EQ(m.child_frame_id, kMavFrameBodyFrd);
  EXPECT_EQ(m.estimator_type, kMavEstimatorTypeVio);
}

TEST(MavlinkOdometry, QuaternionIsTheSameRotationSeenInFrdAxes) {
  const PoseRecord r = test::sample_pose();
  const auto m = odometry_from_pose(r);
  const Eigen::Matrix3d D = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Matrix3d R_BtoW = Eigen::Quaterniond(m.q[0], m.q[1], m.q[2], m.q[3]).toRotationMatrix();
  EXPECT_TRUE(R_BtoW.isApprox(D * q_ItoG(r).toRotationMatrix() * D, 1e-6));
  // A nose-up pitch in licd (negative rotation about y-left) is a positive pitch in FRD.
  const auto up = odometry_from_pose(pose_with(Eigen::Quaterniond(Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY())),
                                               {0, 0, 0}, {0, 0, 0}));
  EXPECT_NEAR(euler_zyx(Eigen::Quaterniond(up.q[0], up.q[1], up.q[2], up.q[3]).toRotationMatrix()).y(), 0.3, 1e-6);
  // Rates: a left turn (positive yaw rate about z-up) is a negative yawspeed about z-down.
  EXPECT_FLOAT_EQ(m.rollspeed, static_cast<float>(r.w_inI[0]));
  EXPECT_FLOAT_EQ(m.pitchspeed, static_cast<float>(-r.w_inI[1]));
  EXPECT_FLOAT_EQ(m.yawspeed, static_cast<float>(-r.w_inI[2]));
}

// The covariance mapping must equal the numerically differentiated mapping of licd's error
// state (dtheta_I, dp_G) to MAVLink's (x, y, z, roll, pitch, yaw).
TEST(MavlinkOdometry, PoseCovarianceMatchesNumericalJacobian) {
  const PoseRecord r = test::sample_pose();
  const Eigen::Matrix3d D = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Matrix3d R0 = q_ItoG(r).toRotationMatrix();
  const Eigen::Vector3d p0 = p_IinG(r);
  auto mav_state = [&](const Eigen::Matrix<double, 6, 1>& dx) {
    const Eigen::Matrix3d R = R0 * so3::exp(dx.head<3>());
    Eigen::Matrix<double, 6, 1> y;
    y.head<3>() = D * (p0 + dx.tail<3>());
    y.tail<3>() = euler_zyx(D * R * D);
    return y;
  };
  Eigen::Matrix<double, 6, 6> J;
  const double h = 1e-6;
  for (int i = 0; i < 6; ++i) {
    Eigen::Matrix<double, 6, 1> dx = Eigen::Matrix<double, 6, 1>::Zero();
    dx(i) = h;
    const auto plus = mav_state(dx);
    dx(i) = -h;
    J.col(i) = (plus - mav_state(dx)) / (2 * h);
  }
  const Eigen::Matrix<double, 6, 6> expected = J * pose_covariance(r) * J.transpose();
  const auto m = odometry_from_pose(r);
  for (std::size_t row = 0; row < 6; ++row) {
    for (std::size_t col = row; col < 6; ++col) {
      const double e = expected(static_cast<int>(row), static_cast<int>(col));
      EXPECT_NEAR(m.pose_covariance[upper_triangle_index(row, col)], e, 1e-6 * std::abs(e) + 1e-9)
          << row << "," << col;
    }
  }
}

TEST(MavlinkOdometry, VelocityCovarianceIsRotatedAndUnknownsAreNaN) {
  PoseRecord r = test::sample_pose();
  const auto m = odometry_from_pose(r);
  const Eigen::Matrix3d D = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Matrix3d A = D * q_ItoG(r).toRotationMatrix().transpose();
  const Eigen::Matrix3d expected = A * velocity_covariance(r) * A.transpose();
  EXPECT_NEAR(m.velocity_covariance[0], expected(0, 0), 1e-6);
  EXPECT_NEAR(m.velocity_covariance[1], expected(0, 1), 1e-6);
  EXPECT_NEAR(m.velocity_covariance[6], expected(1, 1), 1e-6);
  EXPECT_NEAR(m.velocity_covariance[11], expected(2, 2), 1e-6);
  EXPECT_TRUE(std::isnan(m.velocity_covariance[upper_triangle_index(3, 3)]));
  r.cov_v_IinG.fill(std::nan(""));
  EXPECT_TRUE(std::isnan(odometry_from_pose(r).velocity_covariance[0]));
  r.cov_pose[0] = std::nan("");
  EXPECT_TRUE(std::isnan(odometry_from_pose(r).pose_covariance[0]));
}

TEST(MavlinkOdometry, QualityAndResetCounterFollowTheStatus) {
  PoseRecord r = test::sample_pose();
  r.reset_counter = 9;
  r.status = TrackingStatus::kLost;
  EXPECT_EQ(odometry_from_pose(r).quality, -1);
  EXPECT_EQ(odometry_from_pose(r).reset_counter, 9);
}

// A tracking pose whose position 1-sigma is sigma_m on every axis.
PoseRecord pose_with_sigma(double sigma_m) {
  PoseRecord r = test::sample_pose();
  pose_covariance(r) = 1e-6 * PoseCovariance::Identity();
  pose_covariance(r).bottomRightCorner<3, 3>() = sigma_m * sigma_m * Eigen::Matrix3d::Identity();
  r.cause = HealthCause::kNone;
  return r;
}

TEST(MavlinkOdometry, QualityFallsWithThePositionUncertainty) {
  EXPECT_EQ(odometry_quality(pose_with_sigma(0.005)), 100);
  EXPECT_EQ(odometry_quality(pose_with_sigma(0.1)), 51);  // halfway on the log scale
  EXPECT_EQ(odometry_quality(pose_with_sigma(5.0)), 1);
  EXPECT_GT(odometry_quality(pose_with_sigma(0.02)), odometry_quality(pose_with_sigma(0.05)));
}

TEST(MavlinkOdometry, QualityFollowsTheHealth) {
  PoseRecord r = pose_with_sigma(0.005);
  r.status = TrackingStatus::kDegraded;
  r.cause = HealthCause::kSensorSilent;
  EXPECT_EQ(odometry_quality(r), 50);
  r.status = TrackingStatus::kRecovering;
  r.cause = HealthCause::kReinitialized;
  EXPECT_EQ(odometry_quality(r), 25);
  r.status = TrackingStatus::kDegraded;
  r.cause = HealthCause::kImuOnly;  // dead reckoning only: unknown, never "vision"
  EXPECT_EQ(odometry_quality(r), 0);
  r.status = TrackingStatus::kInitializing;
  r.cause = HealthCause::kWaitingForInit;
  EXPECT_EQ(odometry_quality(r), 0);
  r = pose_with_sigma(0.005);
  r.p_IinG[1] = std::nan("");
  EXPECT_EQ(odometry_quality(r), -1);  // no valid pose
  r = pose_with_sigma(0.005);
  r.status = TrackingStatus::kLost;
  EXPECT_EQ(odometry_quality(r), -1);
}


TEST(MavlinkFramer, FramesAVersion2PacketWithSequenceAndIds) {
  MavlinkFramer framer(7, 197);
  const PoseRecord r = test::sample_pose();
  const auto a = frame_odometry(framer, r);
  const auto b = frame_odometry(framer, r);
  ASSERT_EQ(a.size(), 10u + kMavlinkOdometryPayload + 2u);  // quality 100: nothing truncated
  EXPECT_EQ(a[0], 0xFD);
  EXPECT_EQ(a[1], kMavlinkOdometryPayload);
  EXPECT_EQ(a[4], 0);
  EXPECT_EQ(b[4], 1);
  EXPECT_EQ(a[5], 7);
  EXPECT_EQ(a[6], 197);
  EXPECT_EQ(a[7] | (a[8] << 8) | (a[9] << 16), 331);
  std::uint16_t crc = mavlink_crc(std::span(a).subspan(1, a.size() - 3));
  const std::uint8_t extra = kMavlinkOdometryCrcExtra;
  crc = mavlink_crc(std::span(&extra, 1), crc);
  EXPECT_EQ(a[a.size() - 2] | (a[a.size() - 1] << 8), crc);
}

TEST(MavlinkFramer, TruncatesTrailingZeroBytes) {
  MavlinkFramer framer(1, 1);
  PoseRecord r = test::sample_pose();
  r.status = TrackingStatus::kDegraded;
  r.cause = HealthCause::kImuOnly;  // quality 0 is the last payload byte
  const auto bytes = frame_odometry(framer, r);
  EXPECT_EQ(bytes[1], kMavlinkOdometryPayload - 1);
  EXPECT_EQ(bytes.size(), 10u + kMavlinkOdometryPayload - 1 + 2u);
  const std::uint8_t zero[4] = {0, 0, 0, 0};
  EXPECT_EQ(framer.frame(1, 0, zero).size(), 10u + 1u + 2u);  // at least one byte stays
}

TEST(MavlinkFramer, SequenceWrapsAfter255) {
  MavlinkFramer framer(1, 1);
  const std::uint8_t payload[1] = {1};
  for (int i = 0; i < 256; ++i) framer.frame(0, 50, payload);
  EXPECT_EQ(framer.frame(0, 50, payload)[4], 0);
}

}  // namespace
}  // namespace licd::daemon
