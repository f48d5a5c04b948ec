#include "licd/daemon/body_frame.hpp"

#include "licd/core/so3.hpp"

namespace licd::daemon {

PoseRecord to_body_frame(const PoseRecord& imu_pose, const BodyFrame& body) {
  if (body.identity()) return imu_pose;
  PoseRecord out = imu_pose;
  const Eigen::Matrix3d R_ItoB = body.q_ItoB.normalized().toRotationMatrix();
  const Eigen::Matrix3d R_ItoG = q_ItoG(imu_pose).normalized().toRotationMatrix();
  const Eigen::Vector3d p_BinI = -R_ItoB.transpose() * body.p_IinB;
  const Eigen::Vector3d w = w_inI(imu_pose);
  Eigen::Map<Eigen::Vector3d>(out.p_IinG.data()) = p_IinG(imu_pose) + R_ItoG * p_BinI;
  set_q_ItoG(out, Eigen::Quaterniond(R_ItoG * R_ItoB.transpose()).normalized());
  Eigen::Map<Eigen::Vector3d>(out.v_IinG.data()) = v_IinG(imu_pose) + R_ItoG * w.cross(p_BinI);
  Eigen::Map<Eigen::Vector3d>(out.w_inI.data()) = R_ItoB * w;
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J.topLeftCorner<3, 3>() = R_ItoB;
  J.bottomLeftCorner<3, 3>() = -R_ItoG * so3::skew(p_BinI);
  J.bottomRightCorner<3, 3>().setIdentity();
  const Eigen::Matrix<double, 6, 6> P = pose_covariance(imu_pose);
  pose_covariance(out) = J * P * J.transpose();
  return out;
}

}  // namespace licd::daemon
