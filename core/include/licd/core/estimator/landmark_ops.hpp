#pragma once
// SLAM landmark bookkeeping: removal, and the anchor change of anchored closest-point planes.
#include <cstdint>

#include <Eigen/Core>

#include "licd/core/estimator/covariance_ops.hpp"
#include "licd/core/estimator/state.hpp"

namespace licd::estimator {

// Marginalizes a SLAM point / plane (lost track). Returns false when the id is unknown.
bool remove_point(State& state, std::uint64_t id);
bool remove_plane(State& state, std::uint64_t id);

// Pose of the LiDAR frame L of a LiDAR clone in G (through the LiDAR-IMU calibration).
struct LidarFramePose {
  Eigen::Matrix3d R_LtoG;
  Eigen::Vector3d p_LinG;
};
LidarFramePose lidar_frame_pose(const Pose& clone_pose, const SensorCalibration& lidar_calib);

// Closest point of a plane given in frame A, expressed in frame B. Eq. (6): n_B = R_AtoB n_A,
// d_B = d_A - n_A^T p_BinA. Returns pi_inB = n_B d_B.
Eigen::Vector3d transform_plane(const Eigen::Vector3d& pi_inA, const Eigen::Matrix3d& R_AtoB,
                                const Eigen::Vector3d& p_BinA);

// Jacobians of pi_inB for a plane anchored at LiDAR clone A re-expressed at LiDAR clone B,
// with respect to pi_inA, the two clone poses and the LiDAR-IMU rotation and translation.
struct PlaneTransformJacobians {
  Eigen::Vector3d pi_inB;
  Eigen::Matrix3d d_pi;        // w.r.t. pi_inA
  Eigen::Matrix<double, 3, 6> d_clone_a, d_clone_b;  // w.r.t. [dtheta, dp] of each clone
  Eigen::Matrix3d d_R_LtoI;    // w.r.t. the right error of R_LtoI
  Eigen::Matrix3d d_p_IinL;
};
PlaneTransformJacobians plane_anchor_change_jacobians(const Eigen::Vector3d& pi_inA,
                                                      const Pose& clone_a, const Pose& clone_b,
                                                      const SensorCalibration& lidar_calib);

// Moves the anchor of a SLAM plane to another LiDAR clone, updating value and covariance.
// use_fej: the covariance is moved with the Jacobians at the clones' first estimates, as the
// measurement Jacobians are (the value always with the current estimates).
// Returns false if the plane or either clone is unknown.
bool change_plane_anchor(State& state, std::uint64_t plane_id, double new_anchor_time,
                         bool use_fej = false);

// Algorithm 2, management of states: SLAM planes anchored in the oldest LiDAR clone move to the
// newest one, then the oldest clone is marginalized. Returns false when there is no clone to
// keep (fewer than two clones).
bool marginalize_oldest_lidar_clone(State& state, bool use_fej = false);

}  // namespace licd::estimator
