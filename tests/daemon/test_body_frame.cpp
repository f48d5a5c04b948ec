// Output body frame (daemon/include/licd/daemon/body_frame.hpp): a rotated, offset mount gives
// the IMU pose transformed by hand, the lever arm's velocity, and the covariance that a
// perturbation of the IMU pose really produces in the body pose.
#include <gtest/gtest.h>

#include "licd/core/so3.hpp"
#include "licd/daemon/body_frame.hpp"
#include "pose_fixtures.hpp"

namespace licd::daemon {
namespace {

// IMU mounted 0.4 m behind and 0.1 m above the body origin, turned 90 deg about z and tilted.
BodyFrame rotated_offset_mount() {
  BodyFrame b;
  b.q_ItoB = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  b.p_IinB = Eigen::Vector3d(-0.4, 0.0, 0.1);
  return b;
}

TEST(BodyFrame, IdentityMountChangesNothing) {
  const PoseRecord r = test::sample_pose();
  const PoseRecord b = to_body_frame(r, BodyFrame{});
  EXPECT_EQ(b.p_IinG, r.p_IinG);
  EXPECT_EQ(b.cov_pose, r.cov_pose);
}

TEST(BodyFrame, PoseVelocityAndRateOfARotatedOffsetMount) {
  PoseRecord r = test::sample_pose();
  r.w_inI = {0.1, -0.3, 0.5};
  const BodyFrame mount = rotated_offset_mount();
  const PoseRecord b = to_body_frame(r, mount);
  // By hand: T_BtoG = T_ItoG * T_BtoI, T_BtoI = (T_ItoB)^-1.
  Eigen::Isometry3d T_ItoG = Eigen::Isometry3d::Identity();
  T_ItoG.linear() = q_ItoG(r).toRotationMatrix();
  T_ItoG.translation() = p_IinG(r);
  Eigen::Isometry3d T_ItoB = Eigen::Isometry3d::Identity();
  T_ItoB.linear() = mount.q_ItoB.toRotationMatrix();
  T_ItoB.translation() = mount.p_IinB;
  const Eigen::Isometry3d T_BtoG = T_ItoG * T_ItoB.inverse();
  EXPECT_TRUE(p_IinG(b).isApprox(T_BtoG.translation(), 1e-12));
  EXPECT_TRUE(q_ItoG(b).toRotationMatrix().isApprox(T_BtoG.linear(), 1e-12));
  // The body origin's velocity by finite differences of the rigid motion over 1 ms.
  const double dt = 1e-3;
  Eigen::Isometry3d T_next = T_ItoG;
  T_next.linear() = T_ItoG.linear() * so3::exp(w_inI(r) * dt);
  T_next.translation() += v_IinG(r) * dt;
  const Eigen::Vector3d v_fd = ((T_next * T_ItoB.inverse()).translation() - T_BtoG.translation()) / dt;
  EXPECT_LT((v_IinG(b) - v_fd).norm(), 1e-3);
  EXPECT_GT((v_IinG(b) - v_IinG(r)).norm(), 0.05);  // the lever arm term is really there
  EXPECT_TRUE(w_inI(b).isApprox(mount.q_ItoB * w_inI(r), 1e-12));
}

// dtheta_I, dp_I -> the body pose's errors, numerically, against the covariance's Jacobian.
TEST(BodyFrame, CovarianceIsThatOfTheBodyPose) {
  const PoseRecord r = test::sample_pose();
  const BodyFrame mount = rotated_offset_mount();
  const PoseRecord b = to_body_frame(r, mount);
  Eigen::Matrix<double, 6, 6> J;
  for (int k = 0; k < 6; ++k) {
    const double h = 1e-6;
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    d(k) = h;
    PoseRecord p = r;
    set_q_ItoG(p, Eigen::Quaterniond(q_ItoG(r).toRotationMatrix() * so3::exp(d.head<3>())));
    Eigen::Map<Eigen::Vector3d>(p.p_IinG.data()) += d.tail<3>();
    const PoseRecord pb = to_body_frame(p, mount);
    J.col(k).head<3>() = so3::log(q_ItoG(b).toRotationMatrix().transpose() * q_ItoG(pb).toRotationMatrix()) / h;
    J.col(k).tail<3>() = (p_IinG(pb) - p_IinG(b)) / h;
  }
  const Eigen::Matrix<double, 6, 6> expected = J * pose_covariance(r) * J.transpose();
  EXPECT_TRUE(pose_covariance(b).isApprox(expected, 1e-5)) << pose_covariance(b) << "\n\n" << expected;
}

}  // namespace
}  // namespace licd::daemon
