#include "licd/core/lidar/lidar_updater.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <numbers>
#include <vector>

#include <Eigen/Eigenvalues>

#include "licd/core/cpu_timer.hpp"
#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/estimator/landmark_ops.hpp"
#include "licd/core/lidar/coplanar_tracks.hpp"
#include "licd/core/lidar/plane_degeneracy.hpp"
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

// A SLAM plane's measurement: the linearization with the plane's own columns.
estimator::LinearizedMeasurement slam_plane_measurement(const PlaneLinearization& lin,
                                                        const estimator::PlaneLandmark& plane) {
  estimator::JacobianBuilder H(static_cast<int>(lin.r.size()));
  int col = 0;
  for (const estimator::VarBlock& v : lin.H_x.vars) {
    H.add(v, 0, lin.H_x.H.middleCols(col, v.size));
    col += v.size;
  }
  H.add(plane.var, 0, lin.H_pi);
  return {lin.r, H.build()};
}

// An MSCKF plane that is a SLAM plane's surface: its observations measure that plane (whose
// normal, fitted to all of the surface seen so far, is far better than the patch's own). The
// patch's points must fit the plane's estimate about as well as their own fit (nested chi2, 3
// dof, the plane's estimate taken as exact: conservative), and pass the gate with the state's
// covariance. Returns the measurement for the best such plane, if any.
std::optional<estimator::LinearizedMeasurement> measurement_on_slam_plane(
    const State& state, const PlaneGroup& group, const PlaneLinearizationOptions& lo,
    const PlaneUpdateOptions& o) {
  const double cos_max = std::cos(45.0 * std::numbers::pi / 180.0);
  const Eigen::Vector3d n_inG = plane_normal_in_global(state, group.fit.pi, group.track.first_time());
  const double own_chi2 = fit_chi2(group.fit, o.point_noise_m);
  std::optional<estimator::LinearizedMeasurement> best;
  double best_extra = o.merge_coplanar_chi2;
  for (const auto& [id, plane] : state.slam_planes) {
    if (std::abs(plane_normal_in_global(state, plane.pi_inA, plane.anchor_time).dot(n_inG)) < cos_max) continue;
    auto lin = linearize_plane(state, group.track, plane.pi_inA, plane.anchor_time,
                               -std::numeric_limits<double>::infinity(), lo);
    if (!lin || lin->H_x.vars.empty()) continue;
    const double extra = lin->r.squaredNorm() - own_chi2;
    if (!(extra < best_extra)) continue;
    estimator::LinearizedMeasurement m = slam_plane_measurement(*lin, plane);
    if (!estimator::passes_chi2(state, m, o.chi2_multiplier)) continue;
    best = std::move(m);
    best_extra = extra;
  }
  return best;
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
  FinishedPlanes finished = collect_finished_tracks(state, stats);
  unmeasured_inG_.clear();
  if (options_.update.remove_unmeasured_translations) {
    unmeasured_inG_ = unmeasured_translations(scan_normals(state, t_sensor, finished));
  }
  stats.unmeasured_translations = static_cast<int>(unmeasured_inG_.size());
  stats.unmeasured_inG = unmeasured_inG_;
  update_slam_planes(state, t_sensor, stats);
  stats.slam_update_ms = timer.lap_ms();
  use_finished_tracks(state, finished, stats);  // SLAM plane insertion and the MSCKF plane update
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
    const auto lin = linearize_plane(state, tr->second, plane.pi_inA, plane.anchor_time, t_new, lo);
    if (!lin) continue;
    estimator::LinearizedMeasurement m = slam_plane_measurement(*lin, plane);
    if (!estimator::passes_chi2(state, m, options_.update.chi2_multiplier)) {
      ++stats.slam_rejected_chi2;
      continue;
    }
    parts.push_back(std::move(m));
  }
  if (parts.empty()) return;
  stats.slam_planes_used = static_cast<int>(parts.size());
  estimator::LinearizedMeasurement all = estimator::stack(parts);
  remove_unmeasured_translations(all, state, unmeasured_inG_);
  stats.update_rows += all.rows();
  estimator::ekf_update(state, all);
}

LidarUpdater::FinishedPlanes LidarUpdater::collect_finished_tracks(const State& state,
                                                                  LidarUpdateStats& stats) {
  const PlaneUpdateOptions& o = options_.update;
  const bool window_full = static_cast<int>(state.lidar_clones.size()) > o.max_clones;
  const double t_oldest = state.lidar_clones.begin()->first;
  // Finished: lost this scan, or spanning the window when its oldest frame leaves it.
  FinishedPlanes out;
  for (PlaneTrack& tr : tracker_.lost()) {
    if (!tr.slam && tr.frames() >= o.min_track_frames) out.tracks.push_back(std::move(tr));
  }
  for (const auto& [id, tr] : tracker_.tracks()) {
    if (!tr.slam && window_full && tr.first_time() <= t_oldest && tr.frames() >= o.min_track_frames) {
      out.spanning.push_back(id);
      out.tracks.push_back(tr);  // a copy: it goes on if it becomes a SLAM plane
    }
  }
  std::sort(out.tracks.begin(), out.tracks.end(),
            [](const PlaneTrack& a, const PlaneTrack& b) { return a.frames() > b.frames(); });
  stats.msckf_candidates = static_cast<int>(out.tracks.size());
  out.grouped = group_coplanar_tracks(state, out.tracks, {o.point_noise_m, o.max_plane_rms_m, o.merge_coplanar_chi2});
  stats.msckf_rejected_fit += out.grouped.rejected_fit;
  return out;
}

std::vector<WeightedNormal> LidarUpdater::scan_normals(const State& state, double t_new,
                                                       const FinishedPlanes& finished) const {
  std::vector<WeightedNormal> out;
  const double point_variance = options_.update.point_noise_m * options_.update.point_noise_m;
  for (const auto& [id, plane] : state.slam_planes) {
    const auto tr = tracker_.tracks().find(id);
    if (tr == tracker_.tracks().end() || tr->second.last_time != t_new) continue;
    // The normal's information from the filter: 1 / its largest variance.
    const double d = plane.pi_inA.norm();
    const Eigen::Vector3d n = plane.pi_inA / d;
    const Eigen::Matrix3d dn_dpi = (Eigen::Matrix3d::Identity() - n * n.transpose()) / d;
    const Eigen::Matrix3d P_n =
        dn_dpi * state.P.block<3, 3>(plane.var.index, plane.var.index) * dn_dpi.transpose();
    const double var_max = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P_n).eigenvalues()(2);
    if (var_max > 0.0) out.emplace_back(plane_normal_in_global(state, plane.pi_inA, plane.anchor_time), 1.0 / var_max);
  }
  for (const PlaneGroup& g : finished.grouped.groups) {
    out.emplace_back(plane_normal_in_global(state, g.fit.pi, g.track.first_time()),
                     g.fit.normal_information_m2 / point_variance);
  }
  return out;
}

void LidarUpdater::use_finished_tracks(State& state, const FinishedPlanes& finished_planes,
                                       LidarUpdateStats& stats) {
  const PlaneUpdateOptions& o = options_.update;
  const PlaneLinearizationOptions lo = linearization_options(o);
  const std::vector<PlaneTrack>& finished = finished_planes.tracks;
  const std::vector<std::uint64_t>& spanning = finished_planes.spanning;
  const CoplanarGroups& grouped = finished_planes.grouped;
  std::vector<bool> consumed(grouped.groups.size(), false);
  // SLAM candidates: planes with a window-spanning track whose normal is new to the state,
  // inserted with all their tracks' observations (the normal of all the surface seen).
  for (std::size_t g = 0; g < grouped.groups.size(); ++g) {
    if (static_cast<int>(state.slam_planes.size()) >= o.max_slam_planes) break;
    const PlaneGroup& group = grouped.groups[g];
    const auto spans = std::find_if(group.members.begin(), group.members.end(), [&](std::size_t i) {
      return std::find(spanning.begin(), spanning.end(), finished[i].id) != spanning.end();
    });
    if (spans == group.members.end()) continue;
    if (group.fit.pi.norm() < o.min_anchor_distance_m) continue;  // stays an MSCKF plane
    const Eigen::Vector3d n_inG = plane_normal_in_global(state, group.fit.pi, group.track.first_time());
    if (!differs_from_slam_planes(state, n_inG, o.slam_min_angle_deg)) continue;
    const std::uint64_t id = finished[*spans].id;
    if (insert_slam_plane(state, id, group.track, group.fit.pi, lo, o.chi2_multiplier)) {
      tracker_.tracks().at(id).slam = true;  // this track goes on as the plane's
      consumed[g] = true;
      ++stats.slam_planes_inserted;
    }
  }
  for (std::uint64_t id : spanning) {
    if (!tracker_.tracks().at(id).slam) tracker_.erase(id);  // its measurements are used now
  }
  std::vector<estimator::LinearizedMeasurement> parts;
  const auto use_plane = [&](const PlaneTrack& tr) {
    const auto fit = fit_track_plane(state, tr);  // at the state after the insertions
    auto m = fit ? msckf_plane_measurement(state, tr, fit->pi, lo) : std::nullopt;
    if (!m) {
      ++stats.msckf_rejected_fit;
      return false;
    }
    if (!estimator::passes_chi2(state, *m, o.chi2_multiplier)) {
      ++stats.msckf_rejected_chi2;
      return false;
    }
    parts.push_back(std::move(*m));
    return true;
  };
  std::vector<estimator::LinearizedMeasurement> on_slam_planes;
  for (std::size_t g = 0; g < grouped.groups.size(); ++g) {
    if (consumed[g] || !o.attach_to_slam_planes) continue;
    if (auto m = measurement_on_slam_plane(state, grouped.groups[g], lo, o)) {
      on_slam_planes.push_back(std::move(*m));
      consumed[g] = true;
      stats.slam_attached_tracks += static_cast<int>(grouped.groups[g].members.size());
    }
  }
  for (std::size_t g = 0; g < grouped.groups.size(); ++g) {
    if (static_cast<int>(parts.size()) >= o.max_msckf_planes) break;
    const PlaneGroup& group = grouped.groups[g];
    if (consumed[g]) continue;
    if (use_plane(group.track)) {
      stats.msckf_tracks += static_cast<int>(group.members.size());
      continue;
    }
    if (group.members.size() == 1) continue;
    for (std::size_t i : group.members) {  // a wrong merge must not cost the tracks
      if (use_plane(finished[i])) ++stats.msckf_tracks;
    }
  }
  if (!on_slam_planes.empty()) {  // no nullspace projection: one update of their own
    estimator::LinearizedMeasurement attached = estimator::stack(on_slam_planes);
    remove_unmeasured_translations(attached, state, unmeasured_inG_);
    estimator::compress(attached.H.H, attached.r);
    stats.update_rows += attached.rows();
    estimator::ekf_update(state, attached);
  }
  if (parts.empty()) return;
  stats.msckf_planes = static_cast<int>(parts.size());
  estimator::LinearizedMeasurement all = estimator::stack(parts);
  remove_unmeasured_translations(all, state, unmeasured_inG_);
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
