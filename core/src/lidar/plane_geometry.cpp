#include "licd/core/lidar/plane_geometry.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "licd/core/estimator/covariance_ops.hpp"
#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/estimator/landmark_ops.hpp"
#include "licd/core/so3.hpp"

namespace licd::lidar {

using so3::skew;
using Matrix39 = Eigen::Matrix<double, 3, 9>;

std::optional<Eigen::Vector3d> triangle_normal(const Triangle& t, double min_norm) {
  const Eigen::Vector3d c = (t[1] - t[0]).cross(t[2] - t[0]);
  const double norm = c.norm();
  if (!(norm > min_norm)) return std::nullopt;
  return c / norm;
}

namespace {

// d n / d [p0; p1; p2] of the unit normal of a triangle (Eq. (12)-(13), normalized).
Matrix39 normal_jacobian(const Triangle& t) {
  const Eigen::Vector3d a = t[1] - t[0], b = t[2] - t[0];
  const Eigen::Vector3d c = a.cross(b);
  const double norm = c.norm();
  const Eigen::Vector3d n = c / norm;
  const Eigen::Matrix3d dn_dc = (Eigen::Matrix3d::Identity() - n * n.transpose()) / norm;
  Matrix39 dc;
  dc << skew(b) - skew(a), -skew(b), skew(a);
  return dn_dc * dc;
}

// Two unit vectors completing n to an orthonormal basis.
Eigen::Matrix<double, 3, 2> tangent_basis(const Eigen::Vector3d& n) {
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = n.cross(helper).normalized();
  B.col(1) = n.cross(B.col(0));
  return B;
}

}  // namespace

NormalTest normal_test(const Triangle& in_a, const Triangle& in_b, const Eigen::Matrix3d& R_LbtoLa,
                       const Eigen::Matrix3d& P_rot, double point_sigma, double chi2_threshold) {
  NormalTest out;
  const auto n1 = triangle_normal(in_a);
  const auto n2 = triangle_normal(in_b);
  if (!n1 || !n2) return out;
  const Eigen::Vector3d m = R_LbtoLa * *n2;
  const Eigen::Vector3d z = n1->cross(m);  // Eq. (11)
  // Eq. (13): Jacobians w.r.t. the points of each triangle and the relative rotation
  // (right error, R_LbtoLa Exp(dtheta)).
  const Matrix39 dz_dp1 = -skew(m) * normal_jacobian(in_a);
  const Matrix39 dz_dp2 = skew(*n1) * R_LbtoLa * normal_jacobian(in_b);
  const Eigen::Matrix3d dz_drot = -skew(*n1) * R_LbtoLa * skew(*n2);
  const double var = point_sigma * point_sigma;
  const Eigen::Matrix3d P = var * (dz_dp1 * dz_dp1.transpose() + dz_dp2 * dz_dp2.transpose()) +
                            dz_drot * P_rot * dz_drot.transpose();  // Eq. (12)
  const Eigen::Matrix<double, 3, 2> B = tangent_basis(*n1);
  const Eigen::Vector2d z2 = B.transpose() * z;
  Eigen::Matrix2d P2 = B.transpose() * P * B;
  // At perpendicular normals (floor against wall: the very case to reject) |z| = sin(angle)
  // saturates and the linearized covariance has no variance along z, so it would be ignored
  // by the solve. A small relative floor keeps that direction: such z are then rejected.
  P2.diagonal().array() += 1e-6 * P2.trace() + 1e-15;
  out.mahalanobis2 = z2.dot(P2.ldlt().solve(z2));
  out.pass = std::isfinite(out.mahalanobis2) && out.mahalanobis2 < chi2_threshold;
  return out;
}

Eigen::Matrix3d relative_rotation_covariance(const estimator::State& state,
                                             const estimator::Clone& a, const estimator::Clone& b) {
  const estimator::SensorCalibration& calib = state.lidar_calib;
  const Eigen::Matrix3d R_ItoL = calib.R_ItoS();
  const Eigen::Matrix3d R_LbtoLa =
      R_ItoL * a.pose.R_ItoG.transpose() * b.pose.R_ItoG * calib.R_StoI;
  // dtheta = R_ItoL th_b + phi - R_LbtoLa^T (phi + R_ItoL th_a).
  estimator::JacobianBuilder J(3);
  Eigen::Matrix<double, 3, 6> Ja = Eigen::Matrix<double, 3, 6>::Zero(), Jb = Ja;
  Ja.leftCols<3>() = -R_LbtoLa.transpose() * R_ItoL;
  Jb.leftCols<3>() = R_ItoL;
  J.add(a.var, 0, Ja);
  J.add(b.var, 0, Jb);
  J.add(calib.rotation, 0, Eigen::Matrix3d::Identity() - R_LbtoLa.transpose());
  const estimator::SparseJacobian H = J.build();
  if (H.vars.empty()) return Eigen::Matrix3d::Zero();
  return H.H * estimator::covariance_block(state, H.vars, H.vars) * H.H.transpose();
}

RelativePose relative_lidar_pose(const estimator::Pose& clone_a, const estimator::Pose& clone_x,
                                 const estimator::SensorCalibration& calib) {
  const estimator::LidarFramePose A = estimator::lidar_frame_pose(clone_a, calib);
  const estimator::LidarFramePose X = estimator::lidar_frame_pose(clone_x, calib);
  return {A.R_LtoG.transpose() * X.R_LtoG, A.R_LtoG.transpose() * (X.p_LinG - A.p_LinG)};
}

double point_to_plane_distance(const Eigen::Vector3d& pi, const Eigen::Vector3d& p) {
  const double d = pi.norm();
  return pi.dot(p) / d - d;  // Eq. (5) without noise
}

Eigen::RowVector3d point_to_plane_jacobian(const Eigen::Vector3d& pi, const Eigen::Vector3d& p) {
  const double d = pi.norm();
  const Eigen::Vector3d n = pi / d;
  return (p - n * n.dot(p)).transpose() / d - n.transpose();
}

namespace {

double rms_distance(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& pi) {
  double s = 0.0;
  for (const auto& p : pts) s += std::pow(point_to_plane_distance(pi, p), 2);
  return std::sqrt(s / static_cast<double>(pts.size()));
}

}  // namespace

std::optional<PlaneFit> fit_plane(const std::vector<Eigen::Vector3d>& pts, double min_distance_m,
                                  int max_iterations) {
  if (pts.size() < 3) return std::nullopt;
  // Linear guess: the stacked [p^T 1] [n; -d] = 0 in least squares under |n| = 1. Eliminating
  // d (= n . centroid) leaves the smallest eigenvector of the centred scatter. (The smallest
  // eigenvector of the uncentred 4x4 matrix constrains |[n; d]| instead, which favours distant
  // planes: a small patch a few metres away could start Gauss-Newton on a wrong plane.)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : pts) centroid += p;
  centroid /= static_cast<double>(pts.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()(1) > 0.0)) return std::nullopt;  // collinear
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  double d = n.dot(centroid);
  if (d < 0) {
    n = -n;
    d = -d;
  }
  if (!(d > min_distance_m)) return std::nullopt;  // closest point ill-defined near the origin
  PlaneFit fit;
  fit.pi_linear = n * d;
  fit.rms_linear = rms_distance(pts, fit.pi_linear);
  // Gauss-Newton on Eq. (15) (isotropic point noise: plain least squares).
  Eigen::Vector3d pi = fit.pi_linear;
  for (int it = 0; it < max_iterations; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (const auto& p : pts) {
      const Eigen::RowVector3d J = point_to_plane_jacobian(pi, p);
      JtJ += J.transpose() * J;
      Jtr += J.transpose() * point_to_plane_distance(pi, p);
    }
    const Eigen::Vector3d step = -JtJ.ldlt().solve(Jtr);
    if (!step.allFinite()) return std::nullopt;
    pi += step;
    fit.iterations = it + 1;
    if (step.norm() < 1e-10 * (1.0 + pi.norm())) break;
  }
  if (!(pi.norm() > min_distance_m)) return std::nullopt;
  fit.pi = pi;
  fit.rms = rms_distance(pts, pi);
  fit.points = static_cast<int>(pts.size());
  fit.normal_information_m2 = eig.eigenvalues()(1);
  return fit;
}

PlaneInFrame plane_in_frame(const Eigen::Vector3d& pi_inA, const estimator::Clone& a,
                            const estimator::Clone& x, const estimator::SensorCalibration& calib,
                            bool use_fej) {
  PlaneInFrame out;
  out.same_clone = a.var.index == x.var.index && a.t_imu == x.t_imu;
  if (out.same_clone) {
    out.pi_inX = pi_inA;
    out.d_pi.setIdentity();
    out.d_clone_a.setZero();
    out.d_clone_x.setZero();
    out.d_R_LtoI.setZero();
    out.d_p_IinL.setZero();
    out.d_dt.setZero();
    return out;
  }
  const estimator::PlaneTransformJacobians value =
      estimator::plane_anchor_change_jacobians(pi_inA, a.pose, x.pose, calib);
  const estimator::PlaneTransformJacobians J =
      use_fej ? estimator::plane_anchor_change_jacobians(pi_inA, a.pose_fej, x.pose_fej, calib)
              : value;
  out.pi_inX = value.pi_inB;
  out.d_pi = J.d_pi;
  out.d_clone_a = J.d_clone_a;
  out.d_clone_x = J.d_clone_b;
  out.d_R_LtoI = J.d_R_LtoI;
  out.d_p_IinL = J.d_p_IinL;
  // A time-offset error d moves each clone along its trajectory: R Exp(w d), p + v d.
  Eigen::Matrix<double, 6, 1> motion_a, motion_x;
  motion_a << a.w_inI, a.v_IinG;
  motion_x << x.w_inI, x.v_IinG;
  out.d_dt = J.d_clone_a * motion_a + J.d_clone_b * motion_x;
  return out;
}

}  // namespace licd::lidar
