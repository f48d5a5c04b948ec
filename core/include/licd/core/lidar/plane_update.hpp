#pragma once
// MSCKF and SLAM plane updates (Sec. II-C): whitened point-to-plane residuals of a track over the
// window, left-nullspace projection for MSCKF planes, chi-square gating, one stacked update;
// SLAM planes inserted with their cross-covariance and updated with later scans.
#include <cstdint>
#include <optional>

#include "licd/core/estimator/clone_ops.hpp"
#include "licd/core/estimator/ekf_update.hpp"
#include "licd/core/lidar/plane_tracker.hpp"

namespace licd::lidar {

struct PlaneLinearizationOptions {
  double point_noise_m = 0.03;
  bool use_fej = true;
  estimator::TimeOffsetModel time_offset_model = estimator::TimeOffsetModel::kCloneJacobian;
  // Range noise: a point's error is along its ray, so its point-to-plane noise is
  // sigma |n . u| (u the ray direction), floored by min_point_noise_m (beam width,
  // quantization). False: isotropic sigma (Eq. 7's n_f ~ N(0, sigma^2 I)), the default: at
  // grazing incidence the range-only model is overconfident (corridor walls, docs/lidar.md).
  bool range_noise = false;
  double min_point_noise_m = 0.005;
};

// Whitening weight of point p (in frame X) for the plane with unit normal n_inX.
double point_weight(const Eigen::Vector3d& n_inX, const Eigen::Vector3d& p_inX,
                    const PlaneLinearizationOptions& options);

// r = H_x dx + H_pi dpi + n (whitened), for points observed in frames `from` .. end of the
// track, plane pi_inA anchored at LiDAR clone anchor_time. Frames whose clone is no longer in
// the state are skipped.
struct PlaneLinearization {
  Eigen::VectorXd r;
  Eigen::MatrixXd H_pi;
  estimator::SparseJacobian H_x;
};
std::optional<PlaneLinearization> linearize_plane(const estimator::State& state,
                                                  const PlaneTrack& track,
                                                  const Eigen::Vector3d& pi_inA, double anchor_time,
                                                  double from_time,
                                                  const PlaneLinearizationOptions& options);

// Plane of a track fitted in its oldest frame (Sec. III-D), all observations moved there with
// the current estimates.
std::optional<PlaneFit> fit_track_plane(const estimator::State& state, const PlaneTrack& track);

// MSCKF measurement of one track (nullspace projected, Eq. (9)-(10)); nullopt if unusable.
std::optional<estimator::LinearizedMeasurement> msckf_plane_measurement(
    const estimator::State& state, const PlaneTrack& track, const Eigen::Vector3d& pi_inA,
    const PlaneLinearizationOptions& options);

// Inserts the track as SLAM plane `id` anchored in its oldest frame: chi-square test of the
// nullspace part, insertion with cross-covariance, update with the rest. False if rejected.
bool insert_slam_plane(estimator::State& state, std::uint64_t id, const PlaneTrack& track,
                       const Eigen::Vector3d& pi_inA, const PlaneLinearizationOptions& options,
                       double chi2_multiplier);

// Unit normal of a plane in G.
Eigen::Vector3d plane_normal_in_global(const estimator::State& state, const Eigen::Vector3d& pi_inA,
                                       double anchor_time);

}  // namespace licd::lidar
