#pragma once
// Plane geometry of LIC-Fusion 2.0: the normal-based association test (Sec. III-C,
// Eq. (11)-(13)), plane initialization (Sec. III-D, Eq. (14)-(15)) and the point-to-plane
// measurement with its Jacobians (Sec. II-B, Eq. (5)-(6)).
//
// Planes are closest points pi = n d (d > 0) in the LiDAR frame of an anchor clone A.
// Residual convention of ekf_update.hpp: r = -h(x_hat) = H dx + noise, with
//   h = n_x^T p_inLx - d_x   for a point p_inLx measured in the LiDAR frame of clone x.
#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "licd/core/estimator/state.hpp"

namespace licd::lidar {

using Triangle = std::array<Eigen::Vector3d, 3>;

// Unit normal of a triangle; nullopt when degenerate (cross product below min_norm).
std::optional<Eigen::Vector3d> triangle_normal(const Triangle& t, double min_norm = 1e-6);

// Eq. (11)-(13): Mahalanobis test of z_n = [n1]x R_LbtoLa n2 between the normal of a triangle
// seen in L_a and one seen in L_b. P_rot is the covariance of the right error of R_LbtoLa
// (from the filter). The component of z_n along n1 is zero by construction: the test is done in
// the 2-D tangent plane of n1, against chi2(2).
struct NormalTest {
  double mahalanobis2 = 0.0;
  bool pass = false;
};
NormalTest normal_test(const Triangle& in_a, const Triangle& in_b, const Eigen::Matrix3d& R_LbtoLa,
                       const Eigen::Matrix3d& P_rot, double point_sigma, double chi2_threshold);

// Covariance of the right error of R_LbtoLa, with R_LbtoLa = R_ItoL R_ItoG_a^T R_ItoG_b R_LtoI,
// from the clones' orientation blocks, their cross term and the extrinsic rotation.
Eigen::Matrix3d relative_rotation_covariance(const estimator::State& state,
                                             const estimator::Clone& a, const estimator::Clone& b);

// Relative pose of LiDAR frames (current estimates): p_inA = R_XtoA p_inX + p_XinA.
struct RelativePose {
  Eigen::Matrix3d R_XtoA;
  Eigen::Vector3d p_XinA;
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return R_XtoA * p + p_XinA; }
};
RelativePose relative_lidar_pose(const estimator::Pose& clone_a, const estimator::Pose& clone_x,
                                 const estimator::SensorCalibration& calib);

// Sec. III-D: linear initial guess from the stacked equations n^T p - d = 0 (smallest right
// singular vector of [p^T 1]), then Gauss-Newton on Eq. (15). Points are in the anchor frame.
struct PlaneFit {
  Eigen::Vector3d pi_linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d pi = Eigen::Vector3d::Zero();
  double rms_linear = 0.0, rms = 0.0;  // point-to-plane RMS, m
  int iterations = 0;
  int points = 0;
  // Smallest in-plane eigenvalue of the points' scatter, m^2: the information of the normal
  // (times the point variance) in its worst direction; a 15 cm patch has little, a wall much.
  double normal_information_m2 = 0.0;
};
std::optional<PlaneFit> fit_plane(const std::vector<Eigen::Vector3d>& p_inA,
                                  double min_distance_m = 0.05, int max_iterations = 10);

// d h / d pi for h = n^T p - d, pi = n d (Eq. (5)).
Eigen::RowVector3d point_to_plane_jacobian(const Eigen::Vector3d& pi, const Eigen::Vector3d& p);
double point_to_plane_distance(const Eigen::Vector3d& pi, const Eigen::Vector3d& p);

// The plane of anchor clone a expressed in the LiDAR frame of clone x (Eq. (6)), and the
// Jacobians of pi_inX w.r.t. the plane, both clones, the extrinsics, and the time offset through
// the clones' motion at cloning (d_dt = d_clone [w_inI; v_IinG], the camera's feature-velocity
// approach; used with TimeOffsetModel::kFeatureVelocity).
struct PlaneInFrame {
  Eigen::Vector3d pi_inX;
  Eigen::Matrix3d d_pi;
  Eigen::Matrix<double, 3, 6> d_clone_a, d_clone_x;
  Eigen::Matrix3d d_R_LtoI, d_p_IinL;
  Eigen::Vector3d d_dt;
  bool same_clone = false;
};
PlaneInFrame plane_in_frame(const Eigen::Vector3d& pi_inA, const estimator::Clone& a,
                            const estimator::Clone& x, const estimator::SensorCalibration& calib,
                            bool use_fej);

}  // namespace licd::lidar
