#include "licd/core/lidar/plane_update.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>
#include <Eigen/QR>

#include "licd/core/estimator/camera_measurement.hpp"
#include "licd/core/estimator/landmark_ops.hpp"

namespace licd::lidar {

using estimator::Clone;
using estimator::State;

namespace {

// The clone as the measurement sees it: with the feature-velocity model the pose is moved by the
// time-offset change since cloning (as for the camera).
Clone effective_clone(const Clone& c, double t_sensor, const State& state,
                      estimator::TimeOffsetModel model) {
  Clone out = c;
  out.pose = estimator::measured_pose(c.pose, c, t_sensor, state.lidar_calib, model);
  return out;
}

}  // namespace

double point_weight(const Eigen::Vector3d& n_inX, const Eigen::Vector3d& p_inX,
                    const PlaneLinearizationOptions& o) {
  if (!o.range_noise) return 1.0 / o.point_noise_m;
  const double range = p_inX.norm();
  const double cos_incidence = range > 1e-9 ? std::abs(n_inX.dot(p_inX)) / range : 1.0;
  const double sigma = o.point_noise_m * cos_incidence;
  return 1.0 / std::sqrt(sigma * sigma + o.min_point_noise_m * o.min_point_noise_m);
}

std::optional<PlaneLinearization> linearize_plane(const State& state, const PlaneTrack& track,
                                                  const Eigen::Vector3d& pi_inA, double anchor_time,
                                                  double from_time,
                                                  const PlaneLinearizationOptions& o) {
  const auto a_it = state.lidar_clones.find(anchor_time);
  if (a_it == state.lidar_clones.end()) return std::nullopt;
  const Clone a = effective_clone(a_it->second, anchor_time, state, o.time_offset_model);
  int rows = 0;
  for (const auto& [t, pts] : track.points) {
    if (t >= from_time && state.lidar_clones.count(t) > 0) rows += static_cast<int>(pts.size());
  }
  if (rows == 0) return std::nullopt;
  PlaneLinearization out;
  out.r.resize(rows);
  out.H_pi.resize(rows, 3);
  estimator::JacobianBuilder H(rows);
  const estimator::SensorCalibration& calib = state.lidar_calib;
  const bool velocity_model = o.time_offset_model == estimator::TimeOffsetModel::kFeatureVelocity;
  int row = 0;
  for (const auto& [t, pts] : track.points) {
    const auto x_it = state.lidar_clones.find(t);
    if (t < from_time || x_it == state.lidar_clones.end()) continue;
    const Clone x = effective_clone(x_it->second, t, state, o.time_offset_model);
    const PlaneInFrame T = plane_in_frame(pi_inA, a, x, calib, o.use_fej);
    const int n = static_cast<int>(pts.size());
    Eigen::MatrixXd G(n, 3);  // d h / d pi_inX, whitened
    const Eigen::Vector3d n_inX = T.pi_inX.normalized();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d& p = pts[static_cast<std::size_t>(i)];
      const double w = point_weight(n_inX, p, o);
      out.r(row + i) = -w * point_to_plane_distance(T.pi_inX, p);  // r = 0 - h
      G.row(i) = w * point_to_plane_jacobian(T.pi_inX, p);
    }
    out.H_pi.middleRows(row, n) = G * T.d_pi;
    if (!T.same_clone) {
      H.add(a.var, row, G * T.d_clone_a);
      H.add(x.var, row, G * T.d_clone_x);
      H.add(calib.rotation, row, G * T.d_R_LtoI);
      H.add(calib.translation, row, G * T.d_p_IinL);
      if (velocity_model) H.add(calib.time_offset, row, G * T.d_dt);
    }
    row += n;
  }
  out.H_x = H.build();
  return out;
}

std::optional<PlaneFit> fit_track_plane(const State& state, const PlaneTrack& track) {
  const auto a = state.lidar_clones.find(track.first_time());
  if (a == state.lidar_clones.end()) return std::nullopt;
  std::vector<Eigen::Vector3d> p_inA;
  for (const auto& [t, pts] : track.points) {
    const auto x = state.lidar_clones.find(t);
    if (x == state.lidar_clones.end()) continue;
    const RelativePose T = relative_lidar_pose(a->second.pose, x->second.pose, state.lidar_calib);
    for (const auto& p : pts) p_inA.push_back(T.apply(p));
  }
  return fit_plane(p_inA);
}

std::optional<estimator::LinearizedMeasurement> msckf_plane_measurement(
    const State& state, const PlaneTrack& track, const Eigen::Vector3d& pi_inA,
    const PlaneLinearizationOptions& o) {
  auto lin = linearize_plane(state, track, pi_inA, track.first_time(),
                             -std::numeric_limits<double>::infinity(), o);
  if (!lin || lin->H_x.vars.empty()) return std::nullopt;
  Eigen::MatrixXd H_x = std::move(lin->H_x.H);
  Eigen::VectorXd r = std::move(lin->r);
  if (!estimator::nullspace_project(lin->H_pi, H_x, r)) return std::nullopt;  // Eq. (9)-(10)
  return estimator::LinearizedMeasurement{std::move(r), {std::move(H_x), lin->H_x.vars}};
}

bool insert_slam_plane(State& state, std::uint64_t id, const PlaneTrack& track,
                       const Eigen::Vector3d& pi_inA, const PlaneLinearizationOptions& o,
                       double chi2_multiplier) {
  auto lin = linearize_plane(state, track, pi_inA, track.first_time(),
                             -std::numeric_limits<double>::infinity(), o);
  if (!lin || lin->H_x.vars.empty() || lin->r.size() <= 3) return false;
  // Q^T [H_pi | H_x | r] = [R_pi H_x1 r1 ; 0 H_x2 r2].
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(lin->H_pi);
  Eigen::MatrixXd H_x = lin->H_x.H;
  Eigen::VectorXd r = lin->r;
  H_x.applyOnTheLeft(qr.householderQ().adjoint());
  r.applyOnTheLeft(qr.householderQ().adjoint());
  const Eigen::Matrix3d R_pi = qr.matrixQR().topRows<3>().triangularView<Eigen::Upper>();
  if (std::abs(R_pi.determinant()) < 1e-12) return false;
  const Eigen::Index rest = r.size() - 3;
  const estimator::LinearizedMeasurement m2{
      r.tail(rest), estimator::SparseJacobian{H_x.bottomRows(rest), lin->H_x.vars}};
  if (!estimator::passes_chi2(state, m2, chi2_multiplier)) return false;
  // Plane error: dpi = R_pi^-1 (r1 - H_x1 dx - n1).
  const Eigen::Matrix3d R_inv = R_pi.inverse();
  const Eigen::MatrixXd A = -R_inv * H_x.topRows<3>();
  const Eigen::MatrixXd P_cols = estimator::covariance_columns(state, lin->H_x.vars);
  const Eigen::MatrixXd cross = A * P_cols.transpose();
  const Eigen::MatrixXd P_sub = estimator::covariance_block(state, lin->H_x.vars, lin->H_x.vars);
  const Eigen::Matrix3d cov = A * P_sub * A.transpose() + R_inv * R_inv.transpose();
  estimator::PlaneLandmark plane;
  plane.pi_inA = pi_inA + R_inv * r.head<3>();
  plane.anchor_time = track.first_time();
  plane.var = estimator::augment_variable(state, cross, cov);
  state.slam_planes[id] = plane;
  estimator::ekf_update(state, m2);
  return true;
}

Eigen::Vector3d plane_normal_in_global(const State& state, const Eigen::Vector3d& pi_inA,
                                       double anchor_time) {
  const auto a = state.lidar_clones.find(anchor_time);
  if (a == state.lidar_clones.end()) return Eigen::Vector3d::Zero();
  return estimator::lidar_frame_pose(a->second.pose, state.lidar_calib).R_LtoG * pi_inA.normalized();
}

}  // namespace licd::lidar
