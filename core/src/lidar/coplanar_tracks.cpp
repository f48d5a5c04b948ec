#include "licd/core/lidar/coplanar_tracks.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "licd/core/estimator/landmark_ops.hpp"
#include "licd/core/lidar/plane_update.hpp"

namespace licd::lidar {

using estimator::State;

namespace {

// Unit normal of a fitted plane in G. fit_plane makes d > 0 in the anchor frame, so the normal
// points away from the sensor, but a small patch whose fit passes near the sensor may flip:
// normals are compared either way round, the joint fit decides.
Eigen::Vector3d normal_in_global(const State& state, const PlaneTrack& track, const PlaneFit& fit) {
  const estimator::Clone& anchor = state.lidar_clones.at(track.first_time());
  return estimator::lidar_frame_pose(anchor.pose, state.lidar_calib).R_LtoG * fit.pi.normalized();
}

struct Candidate {
  PlaneTrack track;
  PlaneFit fit;
  double extra_chi2 = std::numeric_limits<double>::infinity();
};

}  // namespace

double fit_chi2(const PlaneFit& fit, double point_sigma_m) {
  return fit.points * fit.rms * fit.rms / (point_sigma_m * point_sigma_m);
}

PlaneTrack merge_tracks(const PlaneTrack& a, const PlaneTrack& b) {
  PlaneTrack out = a;
  for (const auto& [t, pts] : b.points) {
    std::vector<Eigen::Vector3d>& into = out.points[t];
    into.insert(into.end(), pts.begin(), pts.end());
  }
  if (b.last_time > out.last_time) {
    out.last_time = b.last_time;
    out.last_triangle = b.last_triangle;
  }
  return out;
}

CoplanarGroups group_coplanar_tracks(const State& state, const std::vector<PlaneTrack>& tracks,
                                     const CoplanarOptions& o) {
  CoplanarGroups out;
  std::vector<Eigen::Vector3d> group_normals;  // in G, one per group
  const double cos_max = std::cos(o.max_angle_deg * std::numbers::pi / 180.0);
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const std::optional<PlaneFit> own = fit_track_plane(state, tracks[i]);
    if (!own || own->rms > o.max_plane_rms_m) {
      ++out.rejected_fit;
      continue;
    }
    const Eigen::Vector3d n_inG = normal_in_global(state, tracks[i], *own);
    const double own_chi2 = fit_chi2(*own, o.point_sigma_m);
    std::optional<std::size_t> best;
    Candidate joined;
    for (std::size_t g = 0; o.merge_chi2 > 0.0 && g < out.groups.size(); ++g) {
      if (std::abs(group_normals[g].dot(n_inG)) < cos_max) continue;
      Candidate c{merge_tracks(out.groups[g].track, tracks[i]), {}, 0.0};
      const std::optional<PlaneFit> fit = fit_track_plane(state, c.track);
      if (!fit || fit->rms > o.max_plane_rms_m) continue;
      // Nested least squares: for one true plane the increase is chi2(3) distributed.
      c.extra_chi2 = fit_chi2(*fit, o.point_sigma_m) - fit_chi2(out.groups[g].fit, o.point_sigma_m) - own_chi2;
      c.fit = *fit;
      if (c.extra_chi2 < o.merge_chi2 && c.extra_chi2 < joined.extra_chi2) {
        best = g;
        joined = std::move(c);
      }
    }
    if (!best) {
      out.groups.push_back({tracks[i], *own, {i}});
      group_normals.push_back(n_inG);
      continue;
    }
    PlaneGroup& group = out.groups[*best];
    group.track = std::move(joined.track);
    group.fit = joined.fit;
    group.members.push_back(i);
    group_normals[*best] = normal_in_global(state, group.track, group.fit);
  }
  return out;
}

}  // namespace licd::lidar
