#pragma once
// The LiDAR half of LIC-Fusion 2.0 (Algorithm 2) behind one call: after the facade has cloned
// the IMU pose for a sweep, process() deskews it, extracts and tracks planar points, updates
// the SLAM planes, inserts new ones, applies the stacked MSCKF plane update, marginalizes lost
// SLAM planes and (optionally) the oldest LiDAR clone, moving the planes it anchors.
#include <cstdint>
#include <string>

#include "licd/core/estimator/clone_ops.hpp"
#include "licd/core/estimator/pose_buffer.hpp"
#include "licd/core/estimator/state.hpp"
#include "licd/core/lidar/coplanar_tracks.hpp"
#include "licd/core/lidar/deskew.hpp"
#include "licd/core/lidar/planar_points.hpp"
#include "licd/core/lidar/plane_degeneracy.hpp"
#include "licd/core/lidar/plane_tracker.hpp"
#include "licd/core/measurements.hpp"

namespace licd::lidar {

struct PlaneUpdateOptions {
  double point_noise_m = 0.03;      // 1-sigma of a LiDAR point
  double chi2_multiplier = 1.0;
  int min_track_frames = 3;         // shorter tracks are not used
  int max_msckf_planes = 40;        // per scan, the longest tracks first
  int max_slam_planes = 8;
  double slam_min_angle_deg = 10.0; // new SLAM planes differ this much from every SLAM plane
  double max_plane_rms_m = 0.1;     // fitted planes with a larger point RMS are rejected
  // Finished MSCKF tracks lying on one plane are used as one plane (coplanar_tracks.hpp): a
  // track joins when the joint fit adds less than this chi-square (3 dof); 0: every track alone.
  double merge_coplanar_chi2 = 11.34;
  // Such planes lying on a SLAM plane (same test against its estimate) update that plane.
  bool attach_to_slam_planes = true;
  // Clone translations along directions the scan's plane normals do not span are not updated
  // (plane_degeneracy.hpp).
  bool remove_unmeasured_translations = true;
  // SLAM planes are anchored only in clones at least this far from the plane: the closest point
  // n d is singular at d = 0 and badly nonlinear near it (a plane whose extension the sensor
  // crosses); at insertion and at every anchor change, else the plane is marginalized.
  double min_anchor_distance_m = 0.3;
  bool range_noise = false;         // point noise along the ray (see PlaneLinearizationOptions)
  double min_point_noise_m = 0.005; // floor of the point-to-plane noise with range_noise
  int max_clones = 8;               // LiDAR window; the oldest clone is marginalized beyond it
  bool marginalize_oldest_clone = true;
  bool use_fej = true;
  estimator::TimeOffsetModel time_offset_model = estimator::TimeOffsetModel::kCloneJacobian;
};

struct LidarOptions {
  DeskewOptions deskew;
  ExtractionOptions extraction;
  TrackingOptions tracking;
  PlaneUpdateOptions update;
};

// Parses the LiDAR front-end YAML (sections deskew, extraction, tracking, update; unknown keys
// are errors, like parse_estimator_config). Empty text gives the defaults.
struct LidarOptionsResult {
  bool ok = false;
  LidarOptions options;
  std::string error;
};
LidarOptionsResult parse_lidar_options(const std::string& yaml_text);

struct LidarUpdateStats {
  bool processed = false;      // false: rejected, see reason
  std::string reason;
  int points_in = 0;
  int points_deskewed = 0;
  int points_rejected = 0;     // invalid or outside the pose buffer
  int planar_points = 0;
  int tracked_points = 0;
  TrackingStats tracking;
  int msckf_candidates = 0;
  int msckf_planes = 0;        // used in the stacked update (coplanar tracks count once)
  int msckf_tracks = 0;        // tracks in those planes
  int msckf_rejected_fit = 0;
  int msckf_rejected_chi2 = 0;
  int unmeasured_translations = 0;  // directions the scan's planes do not measure (0-2)
  std::vector<Eigen::Vector3d> unmeasured_inG;  // ... those directions, unit, in G (health)
  int slam_planes_used = 0;    // SLAM planes updated with this scan
  int slam_attached_tracks = 0;  // finished MSCKF tracks used as SLAM plane measurements
  int slam_rejected_chi2 = 0;
  int slam_planes_inserted = 0;
  int slam_planes_marginalized = 0;
  int update_rows = 0;
  bool clone_marginalized = false;
  // CPU time of the calling thread spent in each stage, ms (licd/core/cpu_timer.hpp).
  double deskew_ms = 0.0, extraction_ms = 0.0, tracking_ms = 0.0, update_ms = 0.0;
  // update_ms split: SLAM plane update, SLAM plane insertion + MSCKF plane update,
  // marginalization of lost SLAM planes and the oldest clone.
  double slam_update_ms = 0.0, msckf_update_ms = 0.0, marginalization_ms = 0.0;
  double propagation_ms = 0.0;  // the facade's propagation to this sweep (set by Estimator)
  double t_sensor = 0.0;        // the sweep start on the LiDAR clock (set by Estimator), s
};

class LidarUpdater {
 public:
  explicit LidarUpdater(LidarOptions options = {});

  // Precondition: state.lidar_clones holds the clone of this sweep under key t_sensor (the
  // sweep start on the LiDAR clock, as the estimator runs it), cloned at t_sensor + dt_LtoI.
  // `poses` covers the sweep. Never throws on bad input: rejections are counted in the stats.
  LidarUpdateStats process(const LidarSweep& sweep, double t_sensor, estimator::State& state,
                           const estimator::PoseBuffer& poses);

  // Stages, public for tests and the benchmark.
  const PlaneTracker& tracker() const { return tracker_; }
  void reset();

 private:
  // Tracks whose measurements are used this scan, in coplanar groups.
  struct FinishedPlanes {
    std::vector<PlaneTrack> tracks;      // lost this scan or spanning the window, longest first
    std::vector<std::uint64_t> spanning;  // ids of the spanning ones (still in the tracker)
    CoplanarGroups grouped;
  };
  FinishedPlanes collect_finished_tracks(const estimator::State& state, LidarUpdateStats& stats);
  std::vector<WeightedNormal> scan_normals(const estimator::State& state, double t_new,
                                           const FinishedPlanes& finished) const;
  void update_slam_planes(estimator::State& state, double t_new, LidarUpdateStats& stats);
  void use_finished_tracks(estimator::State& state, const FinishedPlanes& finished, LidarUpdateStats& stats);
  void manage_state(estimator::State& state, LidarUpdateStats& stats);

  LidarOptions options_;
  PlaneTracker tracker_;
  DeskewedScan scan_;
  std::vector<Eigen::Vector3d> unmeasured_inG_;  // this scan's (plane_degeneracy.hpp)
};

}  // namespace licd::lidar
