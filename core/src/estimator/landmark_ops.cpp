#include "licd/core/estimator/landmark_ops.hpp"

#include "licd/core/estimator/clone_ops.hpp"
#include "licd/core/so3.hpp"

namespace licd::estimator {

using so3::skew;

bool remove_point(State& state, std::uint64_t id) {
  auto it = state.slam_points.find(id);
  if (it == state.slam_points.end()) return false;
  marginalize_variable(state, it->second.var);
  state.slam_points.erase(it);
  return true;
}

bool remove_plane(State& state, std::uint64_t id) {
  auto it = state.slam_planes.find(id);
  if (it == state.slam_planes.end()) return false;
  marginalize_variable(state, it->second.var);
  state.slam_planes.erase(it);
  return true;
}

LidarFramePose lidar_frame_pose(const Pose& clone_pose, const SensorCalibration& lidar_calib) {
  return {clone_pose.R_ItoG * lidar_calib.R_StoI,
          clone_pose.p_IinG + clone_pose.R_ItoG * lidar_calib.p_SinI()};
}

Eigen::Vector3d transform_plane(const Eigen::Vector3d& pi_inA, const Eigen::Matrix3d& R_AtoB,
                                const Eigen::Vector3d& p_BinA) {
  const double d_A = pi_inA.norm();
  const Eigen::Vector3d n_A = pi_inA / d_A;
  return R_AtoB * n_A * (d_A - n_A.dot(p_BinA));  // Eq. (6)
}

PlaneTransformJacobians plane_anchor_change_jacobians(const Eigen::Vector3d& pi_inA,
                                                      const Pose& clone_a, const Pose& clone_b,
                                                      const SensorCalibration& lidar_calib) {
  const LidarFramePose A = lidar_frame_pose(clone_a, lidar_calib);
  const LidarFramePose B = lidar_frame_pose(clone_b, lidar_calib);
  const Eigen::Matrix3d R_AtoB = B.R_LtoG.transpose() * A.R_LtoG;
  const Eigen::Vector3d p_BinA = A.R_LtoG.transpose() * (B.p_LinG - A.p_LinG);
  const double d_A = pi_inA.norm();
  const Eigen::Vector3d u = pi_inA / d_A;
  const double s = d_A - u.dot(p_BinA);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Pu = I - u * u.transpose();

  PlaneTransformJacobians J;
  J.pi_inB = s * R_AtoB * u;
  J.d_pi = R_AtoB * (s * Pu / d_A + u * (u.transpose() - p_BinA.transpose() * Pu / d_A));
  // Intermediate perturbations: alpha right on R_AtoG, beta right on R_BtoG,
  // additive on p_AinG and p_BinG.
  const Eigen::Matrix3d d_pBinA = -R_AtoB * u * u.transpose();
  const Eigen::Matrix3d d_alpha = -s * R_AtoB * skew(u) + d_pBinA * skew(p_BinA);
  const Eigen::Matrix3d d_beta = skew(J.pi_inB);
  const Eigen::Matrix3d d_pBinG = d_pBinA * A.R_LtoG.transpose();
  const Eigen::Matrix3d d_pAinG = -d_pBinG;

  const Eigen::Matrix3d R_ItoL = lidar_calib.R_ItoS();
  const Eigen::Vector3d p_LinI = lidar_calib.p_SinI();
  // Clone theta: alpha = R_ItoL theta, dp_AinG = -R_ItoG [p_LinI]x theta.
  J.d_clone_a.leftCols<3>() = d_alpha * R_ItoL - d_pAinG * clone_a.R_ItoG * skew(p_LinI);
  J.d_clone_a.rightCols<3>() = d_pAinG;
  J.d_clone_b.leftCols<3>() = d_beta * R_ItoL - d_pBinG * clone_b.R_ItoG * skew(p_LinI);
  J.d_clone_b.rightCols<3>() = d_pBinG;
  // R_LtoI right error phi: alpha = beta = phi, dp_LinI = R_LtoI [p_IinL]x phi.
  const Eigen::Matrix3d d_pLinI_phi = lidar_calib.R_StoI * skew(lidar_calib.p_IinS);
  J.d_R_LtoI = d_alpha + d_beta + d_pAinG * clone_a.R_ItoG * d_pLinI_phi +
               d_pBinG * clone_b.R_ItoG * d_pLinI_phi;
  // p_IinL: dp_LinI = -R_LtoI d.
  J.d_p_IinL = -(d_pAinG * A.R_LtoG + d_pBinG * B.R_LtoG);
  return J;
}

bool change_plane_anchor(State& state, std::uint64_t plane_id, double new_anchor_time, bool use_fej) {
  auto plane_it = state.slam_planes.find(plane_id);
  if (plane_it == state.slam_planes.end()) return false;
  PlaneLandmark& plane = plane_it->second;
  auto a = state.lidar_clones.find(plane.anchor_time);
  auto b = state.lidar_clones.find(new_anchor_time);
  if (a == state.lidar_clones.end() || b == state.lidar_clones.end()) return false;
  if (a == b) return true;
  const SensorCalibration& calib = state.lidar_calib;
  const PlaneTransformJacobians T =
      plane_anchor_change_jacobians(plane.pi_inA, a->second.pose, b->second.pose, calib);
  // The value moves with the current estimates; the covariance with the Jacobians the plane's
  // measurements use (first estimates with FEJ), so that both keep the same unobservable yaw.
  const PlaneTransformJacobians J_lin =
      use_fej ? plane_anchor_change_jacobians(plane.pi_inA, a->second.pose_fej, b->second.pose_fej, calib)
              : T;
  JacobianBuilder J(3);
  J.add(plane.var, 0, J_lin.d_pi);
  J.add(a->second.var, 0, J_lin.d_clone_a);
  J.add(b->second.var, 0, J_lin.d_clone_b);
  J.add(calib.rotation, 0, J_lin.d_R_LtoI);
  J.add(calib.translation, 0, J_lin.d_p_IinL);
  replace_variable(state, plane.var, J.build());
  plane.pi_inA = T.pi_inB;
  plane.anchor_time = new_anchor_time;
  return true;
}

bool marginalize_oldest_lidar_clone(State& state, bool use_fej) {
  if (state.lidar_clones.size() < 2) return false;
  const double t_oldest = state.lidar_clones.begin()->first;
  const double t_newest = state.lidar_clones.rbegin()->first;
  for (auto& [id, plane] : state.slam_planes) {
    if (plane.anchor_time == t_oldest) change_plane_anchor(state, id, t_newest, use_fej);
  }
  return marginalize_clone(state, state.lidar_clones, t_oldest);
}

}  // namespace licd::estimator
