#pragma once
// Sliding-window plane tracking (Algorithm 1): the tracked planar points of the previous frame
// are projected into the newest frame with the current estimates; each finds its nearest planar
// point j (kd-tree), then k (nearest to j on the same ring) and l (nearest to j on an adjacent
// ring). The match is kept when all distances between (i, j, k, l) are below a threshold, none
// of j, k, l is used by another plane, and the normals pass the Mahalanobis test of Sec. III-C.
// Unused planar points of the newest frame seed new tracks (a triangle j, k, l of their own).
#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "licd/core/estimator/state.hpp"
#include "licd/core/lidar/plane_geometry.hpp"
#include "licd/core/lidar/planar_points.hpp"

namespace licd::lidar {

struct TrackingOptions {
  double max_match_distance_m = 0.6;  // between any two of (i, j, k, l)
  double min_patch_side_m = 0.05;     // k, l at least this far from j (well-conditioned normal)
  double max_plane_distance_m = 0.1;  // query (or a seed's 4th point) to the patch's plane
  int max_queries_per_track = 3;      // projected points of a track's last frame
  int max_tracks = 150;
  int max_new_tracks_per_frame = 40;
  double point_sigma_m = 0.03;        // for the normal test
  double normal_chi2_multiplier = 1.0;
  // A SLAM plane's track continues only with points within this many point sigmas of the
  // plane's estimate: small triangles' normals cannot tell a panel from the floor at its foot
  // (3 cm noise), and a long-lived track that creeps over the crease drags the plane along.
  // 1 sigma of the (isotropic, conservative) point noise: 2 left LI NEES at 37 / 36 on a
  // lic-sim room run, 1 gives 0.7 / 1.9 (docs/lidar.md).
  double slam_point_gate_sigma = 1.0;
};

struct PlaneTrack {
  std::uint64_t id = 0;
  std::map<double, std::vector<Eigen::Vector3d>> points;  // per LiDAR clone key, in its L frame
  Triangle last_triangle{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  // at last_time
  double last_time = 0.0;
  bool slam = false;       // a SLAM plane of the state with this id
  int frames() const { return static_cast<int>(points.size()); }
  double first_time() const { return points.begin()->first; }
};

struct TrackingStats {
  int queries = 0;
  int matched = 0;              // queries associated to a triangle
  int rejected_distance = 0;
  int rejected_used = 0;
  int rejected_normal = 0;
  int rejected_plane_distance = 0;
  int rejected_slam_plane = 0;  // a SLAM track's candidate points off the plane's estimate
  int tracks_continued = 0;
  int tracks_lost = 0;
  int tracks_new = 0;
  int tracked_points = 0;       // planar points of the newest frame assigned to a plane
};

class PlaneTracker {
 public:
  explicit PlaneTracker(TrackingOptions options = {}) : options_(options) {}

  // Tracks into the frame of LiDAR clone t_new (must be in state.lidar_clones), from the previous
  // frame (the newest clone before it). Tracks not continued are moved to lost().
  TrackingStats track(const estimator::State& state, double t_new, const PlanarPoints& planar);

  std::map<std::uint64_t, PlaneTrack>& tracks() { return tracks_; }
  const std::map<std::uint64_t, PlaneTrack>& tracks() const { return tracks_; }
  // Tracks that ended at the last track() call; cleared by the next one.
  std::vector<PlaneTrack>& lost() { return lost_; }
  // Removes the observations in the frame of a marginalized clone; tracks left empty vanish.
  void drop_frame(double t);
  void erase(std::uint64_t id) { tracks_.erase(id); }
  void clear();

 private:
  TrackingOptions options_;
  std::map<std::uint64_t, PlaneTrack> tracks_;
  std::vector<PlaneTrack> lost_;
  std::uint64_t next_id_ = 1;
  double last_frame_ = 0.0;
  bool has_frame_ = false;
};

}  // namespace licd::lidar
