#pragma once
// MSCKF and SLAM point updates (OpenVINS design): MSCKF features are triangulated, linearized
// over the window, projected onto the left nullspace of their feature Jacobian, chi-square
// gated one by one, stacked, compressed and applied in one EKF update. Long tracks become SLAM
// points: inserted with their cross-covariance from the update Jacobians, updated with every
// new observation, marginalized when lost.
#include <cstdint>
#include <vector>

#include "licd/core/estimator/camera_measurement.hpp"
#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/feature_database.hpp"
#include "licd/core/triangulation.hpp"

namespace licd::estimator {

struct PointUpdateOptions {
  MeasurementOptions measurement;
  TriangulationOptions triangulation;
  double chi2_multiplier = 1.0;
  int max_msckf_features = 60;  // per update, the longest tracks first
  // Iterated update: while a correction moves a pose by more than these, the accepted tracks
  // are triangulated and linearized again at the corrected state and the update redone from
  // the prior (iterated EKF), at most max_iterations linearizations in all. A filter whose
  // position along a corridor drifted unobserved for seconds is that far off when the camera
  // starts to triangulate, and one linearization overshoots (docs/lidar.md, corridor).
  int max_iterations = 4;
  double iterate_above_m = 0.02;
  double iterate_above_rad = 0.002;
};

struct PointUpdateStats {
  int candidates = 0;
  int used = 0;
  int rejected_triangulation = 0;
  int rejected_chi2 = 0;
  int rows = 0;  // measurement rows applied (after compression)
  int iterations = 0;  // linearizations of the MSCKF update (0: no update, 1: plain EKF)
};

// Triangulates a track at the state's camera clones; nullopt if it fails.
std::optional<Eigen::Vector3d> triangulate_track(const State& state, const FeatureTrack& track,
                                                 const PointUpdateOptions& options);

// MSCKF update with the given tracks (their observations at camera clones).
PointUpdateStats msckf_update(State& state, const std::vector<const FeatureTrack*>& tracks,
                              const PointUpdateOptions& options);

// Inserts a track as SLAM point `id`: triangulation, chi-square test of its nullspace part,
// insertion with cross-covariance, then update with the rest. Returns false if rejected.
bool initialize_slam_point(State& state, std::uint64_t id, const FeatureTrack& track,
                           const PointUpdateOptions& options);

// Updates the SLAM points observed at time t (the newest frame), each with that observation.
PointUpdateStats slam_update(State& state, const FeatureDatabase& db, double t,
                             const PointUpdateOptions& options);

}  // namespace licd::estimator
