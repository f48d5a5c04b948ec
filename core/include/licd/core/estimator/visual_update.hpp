#pragma once
// One camera frame's update of the sliding window (the OpenVINS sequence): MSCKF update with the
// tracks that ended or reach the oldest clone, SLAM point updates and insertions, loss of SLAM
// points, marginalization of the oldest clone. The clone of the frame already exists.
#include "licd/core/estimator/point_updates.hpp"
#include "licd/core/feature_database.hpp"

namespace licd::estimator {

struct VisualUpdateOptions {
  PointUpdateOptions points;
  int max_clones = 11;
  int max_slam_points = 12;
  // A SLAM point is marginalized after this many updates and its track starts afresh: a
  // frame-to-frame KLT track drifts like a random walk (docs/vio-tuning.md), which the
  // fixed-point, white-noise model of a SLAM point only fits over a bounded lifetime.
  int max_slam_updates = 20;
};

struct VisualUpdateStats {
  PointUpdateStats msckf;
  PointUpdateStats slam;
  int slam_inserted = 0;
  int slam_lost = 0;     // tracks lost or points retired (max_slam_updates, failed gate)
  int slam_retired = 0;  // of slam_lost: retired
  int clones_marginalized = 0;
  // Thread CPU time per stage, ms (licd/core/cpu_timer.hpp): MSCKF point update; SLAM point
  // update, loss and insertion; clone marginalization; the facade's propagation to the frame.
  double msckf_ms = 0.0, slam_ms = 0.0, marginalization_ms = 0.0, propagation_ms = 0.0;
  double t_cam = 0.0;  // the frame's camera time (set by the Estimator), s
};

VisualUpdateStats visual_update(State& state, FeatureDatabase& db, double t_frame,
                                const VisualUpdateOptions& options);

}  // namespace licd::estimator
