#include "licd/core/lidar/lidar_updater.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "licd/core/cpu_timer.hpp"
#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/estimator/landmark_ops.hpp"
#include "licd/core/lidar/plane_update.hpp"

namespace licd::lidar {

using estimator::State;

LidarUpdater::LidarUpdater(LidarOptions options)
    : options_(options), tracker_(options.tracking) {}

void LidarUpdater::reset() {
  tracker_.clear();
  scan_ = DeskewedScan{};
}

namespace {

PlaneLinearizationOptions linearization_options(const PlaneUpdateOptions& o) {
  return {o.point_noise_m, o.use_fej, o.time_offset_model, o.range_noise, o.min_point_noise_m};
}

bool differs_from_slam_planes(const State& state, const Eigen::Vector3d& n_inG, double min_angle_deg) {
  const double cos_max = std::cos(min_angle_deg * std::numbers::pi / 180.0);
  for (const auto& [id, plane] : state.slam_planes) {
    const Eigen::Vector3d m = plane_normal_in_global(state, plane.pi_inA, plane.anchor_time);
    if (std::abs(m.dot(n_inG)) > cos_max) return false;  // parallel either way round
  }
  return true;
}

// Distance of the plane from the origin of clone `t` (the anchor candidate).
double plane_distance_in(const State& state, const estimator::PlaneLandmark& plane, double t) {
  const auto a = state.lidar_clones.find(plane.anchor_time);
  const auto b = state.lidar_clones.find(t);
  if (a == state.lidar_clones.end() || b == state.lidar_clones.end()) return 0.0;
  return estimator::plane_anchor_change_jacobians(plane.pi_inA, a->second.pose, b->second.pose,
                                                  state.lidar_calib).pi_inB.norm();
}

// Before the oldest clone goes: planes anchored there move to the newest clone far enough from
// them (Algorithm 2 moves them to the newest); with none, they are marginalized. Returns the
// number of planes marginalized. With FEJ the covariance moves with the first-estimate
// Jacobians, as every plane measurement is linearized: with the current estimates instead, the
// moved plane gains uncertainty along the unobservable global yaw whenever the clones were
// corrected since cloning, i.e. the filter learns yaw from nothing. A corridor's planes are
// never lost and move anchor every window (docs/lidar.md, corridor).
int reanchor_planes_of_oldest(State& state, double min_distance_m, bool use_fej) {
  const double t_oldest = state.lidar_clones.begin()->first;
  std::vector<std::uint64_t> drop;
  for (auto& [id, plane] : state.slam_planes) {
    if (plane.anchor_time != t_oldest) continue;
    bool moved = false;
    for (auto c = state.lidar_clones.rbegin(); c != state.lidar_clones.rend() && c->first != t_oldest; ++c) {
      if (plane_distance_in(state, plane, c->first) >= min_distance_m) {
        moved = estimator::change_plane_anchor(state, id, c->first, use_fej);
        break;
      }
    }
    if (!moved) drop.push_back(id);
  }
  for (std::uint64_t id : drop) estimator::remove_plane(state, id);
  return static_cast<int>(drop.size());
}

// The MSCKF planes stacked (Eq. (10)) without the directions their normals' fit noise explains.
estimator::LinearizedMeasurement stacked_without_normal_noise(
    const std::vector<estimator::LinearizedMeasurement>& parts,
    std::vector<estimator::LinearizedMeasurement> noise, const PlaneUpdateOptions& o,
    LidarUpdateStats& stats) {
  if (!(o.normal_noise_info_ratio > 0.0)) return estimator::stack(parts);
  int rows = 0;
  for (const auto& p : parts) rows += p.rows();
  noise.insert(noise.begin(), parts.begin(), parts.end());  // one variable order for both
  const estimator::LinearizedMeasurement joint = estimator::stack(noise);
  estimator::LinearizedMeasurement all{joint.r.head(rows),
                                       estimator::SparseJacobian{joint.H.H.topRows(rows), joint.H.vars}};
  const Eigen::Index noise_rows = joint.rows() - rows;
  const estimator::LinearizedMeasurement d{
      joint.r.tail(noise_rows), estimator::SparseJacobian{joint.H.H.bottomRows(noise_rows), joint.H.vars}};
  stats.msckf_noise_directions = drop_normal_noise_directions(all, d, o.normal_noise_info_ratio);
  return all;
}

}  // namespace

LidarUpdateStats LidarUpdater::process(const LidarSweep& sweep, double t_sensor, State& state,
                                       const estimator::PoseBuffer& poses) {
  LidarUpdateStats stats;
  stats.points_in = static_cast<int>(sweep.points.size());
  if (state.lidar_clones.count(t_sensor) == 0) {
    stats.reason = "no LiDAR clone at the sweep time";
    return stats;
  }
  StageTimer timer;
  const bool deskewed = deskew_sweep(sweep, t_sensor, poses, state.lidar_calib, options_.deskew, scan_);
  stats.deskew_ms = timer.lap_ms();
  if (!deskewed) {
    stats.points_rejected = stats.points_in;
    stats.reason = "sweep start outside the pose buffer";
    manage_state(state, stats);
    stats.marginalization_ms = timer.lap_ms();
    return stats;
  }
  stats.points_deskewed = scan_.kept();
  stats.points_rejected = scan_.rejected_invalid + scan_.rejected_no_pose;
  const PlanarPoints planar = extract_planar_points(scan_, options_.extraction);
  stats.planar_points = static_cast<int>(planar.size());
  stats.extraction_ms = timer.lap_ms();
  stats.tracking = tracker_.track(state, t_sensor, planar);
  stats.tracked_points = stats.tracking.tracked_points;
  stats.tracking_ms = timer.lap_ms();
  update_slam_planes(state, t_sensor, stats);
  stats.slam_update_ms = timer.lap_ms();
  use_finished_tracks(state, stats);  // SLAM plane insertion and the MSCKF plane update
  stats.msckf_update_ms = timer.lap_ms();
  manage_state(state, stats);
  stats.marginalization_ms = timer.lap_ms();
  stats.update_ms = stats.slam_update_ms + stats.msckf_update_ms + stats.marginalization_ms;
  stats.processed = true;
  return stats;
}

void LidarUpdater::update_slam_planes(State& state, double t_new, LidarUpdateStats& stats) {
  const PlaneLinearizationOptions lo = linearization_options(options_.update);
  std::vector<estimator::LinearizedMeasurement> parts;
  for (const auto& [id, plane] : state.slam_planes) {
    const auto tr = tracker_.tracks().find(id);
    if (tr == tracker_.tracks().end() || tr->second.last_time != t_new) continue;
    auto lin = linearize_plane(state, tr->second, plane.pi_inA, plane.anchor_time, t_new, lo);
    if (!lin) continue;
    estimator::JacobianBuilder H(static_cast<int>(lin->r.size()));
    int col = 0;
    for (const estimator::VarBlock& v : lin->H_x.vars) {
      H.add(v, 0, lin->H_x.H.middleCols(col, v.size));
      col += v.size;
    }
    H.add(plane.var, 0, lin->H_pi);
    estimator::LinearizedMeasurement m{lin->r, H.build()};
    if (!estimator::passes_chi2(state, m, options_.update.chi2_multiplier)) {
      ++stats.slam_rejected_chi2;
      continue;
    }
    parts.push_back(std::move(m));
  }
  if (parts.empty()) return;
  stats.slam_planes_used = static_cast<int>(parts.size());
  const estimator::LinearizedMeasurement all = estimator::stack(parts);
  stats.update_rows += all.rows();
  estimator::ekf_update(state, all);
}

void LidarUpdater::use_finished_tracks(State& state, LidarUpdateStats& stats) {
  const PlaneUpdateOptions& o = options_.update;
  const PlaneLinearizationOptions lo = linearization_options(o);
  const bool window_full = static_cast<int>(state.lidar_clones.size()) > o.max_clones;
  const double t_oldest = state.lidar_clones.begin()->first;
  // Finished: lost this scan, or spanning the window when its oldest frame leaves it.
  std::vector<PlaneTrack> finished;
  for (PlaneTrack& tr : tracker_.lost()) {
    if (!tr.slam && tr.frames() >= o.min_track_frames) finished.push_back(std::move(tr));
  }
  std::vector<std::uint64_t> spanning;
  for (auto& [id, tr] : tracker_.tracks()) {
    if (!tr.slam && window_full && tr.first_time() <= t_oldest && tr.frames() >= o.min_track_frames) {
      spanning.push_back(id);
    }
  }
  // SLAM candidates: the window-spanning tracks whose normal is new to the state.
  for (std::uint64_t id : spanning) {
    PlaneTrack& tr = tracker_.tracks().at(id);
    if (static_cast<int>(state.slam_planes.size()) >= o.max_slam_planes) break;
    const auto fit = fit_track_plane(state, tr);
    if (!fit || fit->rms > o.max_plane_rms_m) continue;
    if (fit->pi.norm() < o.min_anchor_distance_m) continue;  // stays an MSCKF plane
    const Eigen::Vector3d n_inG = plane_normal_in_global(state, fit->pi, tr.first_time());
    if (!differs_from_slam_planes(state, n_inG, o.slam_min_angle_deg)) continue;
    if (insert_slam_plane(state, id, tr, fit->pi, lo, o.chi2_multiplier)) {
      tr.slam = true;
      ++stats.slam_planes_inserted;
    }
  }
  for (std::uint64_t id : spanning) {
    PlaneTrack& tr = tracker_.tracks().at(id);
    if (tr.slam) continue;
    finished.push_back(std::move(tr));
    tracker_.erase(id);  // its measurements are used now
  }
  std::sort(finished.begin(), finished.end(),
            [](const PlaneTrack& a, const PlaneTrack& b) { return a.frames() > b.frames(); });
  stats.msckf_candidates = static_cast<int>(finished.size());
  std::vector<estimator::LinearizedMeasurement> parts, noise;
  for (const PlaneTrack& tr : finished) {
    if (static_cast<int>(parts.size()) >= o.max_msckf_planes) break;
    const auto fit = fit_track_plane(state, tr);
    if (!fit || fit->rms > o.max_plane_rms_m) {
      ++stats.msckf_rejected_fit;
      continue;
    }
    auto m = msckf_plane_measurement(state, tr, fit->pi, lo, o.normal_noise_info_ratio > 0.0);
    if (!m) {
      ++stats.msckf_rejected_fit;
      continue;
    }
    if (!estimator::passes_chi2(state, m->m, o.chi2_multiplier)) {
      ++stats.msckf_rejected_chi2;
      continue;
    }
    parts.push_back(std::move(m->m));
    noise.push_back(std::move(m->normal_noise));
  }
  if (parts.empty()) return;
  stats.msckf_planes = static_cast<int>(parts.size());
  estimator::LinearizedMeasurement all = stacked_without_normal_noise(parts, noise, o, stats);
  estimator::compress(all.H.H, all.r);
  stats.update_rows += all.rows();
  estimator::ekf_update(state, all);  // Eq. (10): one stacked update
}

void LidarUpdater::manage_state(State& state, LidarUpdateStats& stats) {
  // Lost SLAM planes are marginalized.
  std::vector<std::uint64_t> lost;
  for (const auto& [id, plane] : state.slam_planes) {
    if (tracker_.tracks().count(id) == 0) lost.push_back(id);
  }
  for (std::uint64_t id : lost) {
    if (estimator::remove_plane(state, id)) ++stats.slam_planes_marginalized;
  }
  if (!options_.update.marginalize_oldest_clone) return;
  while (static_cast<int>(state.lidar_clones.size()) > options_.update.max_clones) {
    const double t_oldest = state.lidar_clones.begin()->first;
    stats.slam_planes_marginalized +=
        reanchor_planes_of_oldest(state, options_.update.min_anchor_distance_m, options_.update.use_fej);
    if (!estimator::marginalize_oldest_lidar_clone(state, options_.update.use_fej)) break;
    tracker_.drop_frame(t_oldest);
    stats.clone_marginalized = true;
  }
}

}  // namespace licd::lidar
