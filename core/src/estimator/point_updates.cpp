#include "licd/core/estimator/point_updates.hpp"

#include <algorithm>

#include <Eigen/LU>
#include <Eigen/QR>

namespace licd::estimator {

std::optional<Eigen::Vector3d> triangulate_track(const State& state, const FeatureTrack& track,
                                                 const PointUpdateOptions& options) {
  std::vector<Eigen::Vector2d> uv;
  std::vector<CameraPose> poses;
  for (const FeatureObservation& obs : track.observations) {
    if (obs.camera_id != options.measurement.camera_id) continue;
    auto it = state.camera_clones.find(obs.t);
    if (it == state.camera_clones.end()) continue;
    const Pose pose = measured_pose(it->second.pose, it->second, obs.t, state.camera_calib,
                                    options.measurement.time_offset_model);
    const CameraPoseInG c = camera_pose(pose, state.camera_calib);
    uv.push_back(obs.uv_norm);
    poses.push_back(CameraPose{c.R_CtoG, c.p_CinG});
  }
  if (uv.size() < 2) return std::nullopt;
  const TriangulationResult tri = triangulate(uv, poses, 0, options.triangulation);
  if (!tri.ok()) return std::nullopt;
  return tri.p_FinG;
}

namespace {

// Nullspace-projected (landmark-free) measurement of one MSCKF track.
std::optional<LinearizedMeasurement> msckf_measurement(const State& state, const FeatureTrack& track,
                                                       const Eigen::Vector3d& p_FinG,
                                                       const PointUpdateOptions& options) {
  auto lin = linearize_track(state, track, p_FinG, p_FinG, options.measurement);
  if (!lin || lin->observations < 2) return std::nullopt;
  LinearizedMeasurement m{lin->r, lin->H_x};
  if (!nullspace_project(lin->H_f, m.H.H, m.r)) return std::nullopt;
  return m;
}

}  // namespace

PointUpdateStats msckf_update(State& state, const std::vector<const FeatureTrack*>& tracks,
                              const PointUpdateOptions& options) {
  PointUpdateStats stats;
  std::vector<const FeatureTrack*> order = tracks;
  // Longest tracks first (ties by id): deterministic and the most informative ones are kept.
  std::stable_sort(order.begin(), order.end(), [](const FeatureTrack* a, const FeatureTrack* b) {
    return a->size() != b->size() ? a->size() > b->size() : a->id < b->id;
  });
  if (static_cast<int>(order.size()) > options.max_msckf_features) {
    order.resize(static_cast<std::size_t>(options.max_msckf_features));
  }
  std::vector<LinearizedMeasurement> parts;
  std::vector<const FeatureTrack*> accepted;
  for (const FeatureTrack* track : order) {
    ++stats.candidates;
    const auto p_FinG = triangulate_track(state, *track, options);
    if (!p_FinG) {
      ++stats.rejected_triangulation;
      continue;
    }
    auto m = msckf_measurement(state, *track, *p_FinG, options);
    if (!m) {
      ++stats.rejected_triangulation;
      continue;
    }
    if (!passes_chi2(state, *m, options.chi2_multiplier)) {
      ++stats.rejected_chi2;
      continue;
    }
    parts.push_back(std::move(*m));
    accepted.push_back(track);
    ++stats.used;
  }
  if (parts.empty()) return stats;
  LinearizedMeasurement all = stack(parts);
  compress(all.H.H, all.r);
  stats.rows = all.rows();
  const bool may_iterate = options.max_iterations > 1;
  const State prior = may_iterate ? state : State{};
  ekf_update(state, all);
  stats.iterations = 1;
  const auto small = [&](const State& a, const State& b) {
    const CorrectionSize c = correction_size(b, state_difference(a, b));
    return c.position_m < options.iterate_above_m && c.rotation_rad < options.iterate_above_rad;
  };
  // Relinearized at the current estimates: the first estimates are what is too far off (a
  // clone's first estimate along an unobserved corridor axis can be decimetres from its current
  // one), and with them every iteration would take the same wrong step again.
  PointUpdateOptions relinearize = options;
  relinearize.measurement.use_fej = false;
  while (may_iterate && stats.iterations < options.max_iterations && !small(state, prior)) {
    parts.clear();
    for (const FeatureTrack* track : accepted) {  // the same tracks, at the corrected state
      const auto p_FinG = triangulate_track(state, *track, options);
      if (!p_FinG) continue;
      if (auto m = msckf_measurement(state, *track, *p_FinG, relinearize)) parts.push_back(std::move(*m));
    }
    if (parts.empty()) break;
    LinearizedMeasurement again = stack(parts);
    compress(again.H.H, again.r);
    State next = state;
    iterated_ekf_update(next, prior, again);
    ++stats.iterations;
    const bool converged = small(next, state);
    state = std::move(next);
    if (converged) break;
  }
  return stats;
}

bool initialize_slam_point(State& state, std::uint64_t id, const FeatureTrack& track,
                           const PointUpdateOptions& options) {
  const auto p_FinG = triangulate_track(state, track, options);
  if (!p_FinG) return false;
  auto lin = linearize_track(state, track, *p_FinG, *p_FinG, options.measurement);
  if (!lin || lin->observations < 2) return false;
  // Q^T [H_f | H_x | r] = [R_f H_x1 r1 ; 0 H_x2 r2].
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(lin->H_f);
  Eigen::MatrixXd H_x = lin->H_x.H;
  Eigen::VectorXd r = lin->r;
  H_x.applyOnTheLeft(qr.householderQ().adjoint());
  r.applyOnTheLeft(qr.householderQ().adjoint());
  const Eigen::Matrix3d R_f = qr.matrixQR().topRows<3>().triangularView<Eigen::Upper>();
  if (std::abs(R_f.determinant()) < 1e-12) return false;
  const Eigen::Index rest = r.size() - 3;
  LinearizedMeasurement m2{r.tail(rest), SparseJacobian{H_x.bottomRows(rest), lin->H_x.vars}};
  if (!passes_chi2(state, m2, options.chi2_multiplier)) return false;
  // New landmark error: df = -R_f^-1 (H_x1 dx + n1); estimate p_FinG + R_f^-1 r1.
  const Eigen::Matrix3d R_f_inv = R_f.inverse();
  const Eigen::MatrixXd A = -R_f_inv * H_x.topRows<3>();
  const Eigen::MatrixXd P_cols = covariance_columns(state, lin->H_x.vars);  // N x n
  const Eigen::MatrixXd cross = A * P_cols.transpose();
  const Eigen::MatrixXd P_sub = covariance_block(state, lin->H_x.vars, lin->H_x.vars);
  const Eigen::Matrix3d cov = A * P_sub * A.transpose() + R_f_inv * R_f_inv.transpose();
  PointLandmark point;
  point.p_FinG = *p_FinG + R_f_inv * r.head<3>();
  point.p_FinG_fej = point.p_FinG;
  point.var = augment_variable(state, cross, cov);
  state.slam_points[id] = point;
  if (m2.rows() > 0) ekf_update(state, m2);
  return true;
}

PointUpdateStats slam_update(State& state, const FeatureDatabase& db, double t,
                             const PointUpdateOptions& options) {
  PointUpdateStats stats;
  std::vector<LinearizedMeasurement> parts;
  std::vector<std::uint64_t> used;
  for (auto& [id, point] : state.slam_points) {
    const FeatureTrack* track = db.find(id);
    if (track == nullptr) continue;
    const FeatureObservation* obs = track->at(t, options.measurement.camera_id);
    if (obs == nullptr) continue;
    ++stats.candidates;
    FeatureTrack newest{id, {*obs}};
    auto lin = linearize_track(state, newest, point.p_FinG,
                               options.measurement.use_fej ? point.p_FinG_fej : point.p_FinG,
                               options.measurement);
    if (!lin) {
      ++stats.rejected_triangulation;
      continue;
    }
    JacobianBuilder H(lin->H_x.H.rows());
    int col = 0;
    for (const VarBlock& v : lin->H_x.vars) {
      H.add(v, 0, lin->H_x.H.middleCols(col, v.size));
      col += v.size;
    }
    H.add(point.var, 0, lin->H_f);
    LinearizedMeasurement m{lin->r, H.build()};
    if (!passes_chi2(state, m, options.chi2_multiplier)) {
      ++stats.rejected_chi2;
      point.failed_gate = true;
      continue;
    }
    parts.push_back(std::move(m));
    used.push_back(id);
    ++stats.used;
  }
  if (parts.empty()) return stats;
  LinearizedMeasurement all = stack(parts);
  stats.rows = all.rows();
  ekf_update(state, all);
  for (std::uint64_t id : used) ++state.slam_points.at(id).updates;
  return stats;
}

}  // namespace licd::estimator
