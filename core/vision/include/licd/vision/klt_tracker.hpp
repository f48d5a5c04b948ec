#pragma once
// Visual front end for one camera (OpenVINS-style KLT front end): grid-distributed FAST
// corners with a minimum distance, pyramidal Lucas-Kanade tracking with a forward-backward
// check, an affine alignment to each track's reference patch (drift correction),
// fundamental-matrix RANSAC on undistorted coordinates, undistortion through the
// CameraModel. Each frame's observations go into a FeatureDatabase keyed by track id.
// OpenCV stays inside the implementation; this header is Eigen and PODs only.
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "licd/core/camera_model.hpp"
#include "licd/core/feature_database.hpp"
#include "licd/core/measurements.hpp"
#include "licd/vision/epipolar_ransac.hpp"

namespace licd::vision {

struct TrackerOptions {
  int camera_id = 0;
  int max_features = 200;            // tracked at once
  int grid_cols = 8, grid_rows = 5;  // cells that share the feature budget evenly
  int min_distance_px = 15;          // between any two features
  int fast_threshold = 20;           // intensity difference, 0..255
  int min_fast_threshold = 7;        // retried in a cell that yields too few corners
  int border_px = 8;                 // no feature closer to the image edge
  int pyramid_levels = 3;            // levels above the base image
  int window_px = 15;                // KLT window side
  int klt_max_iterations = 20;
  double klt_epsilon = 0.01;         // px
  double forward_backward_px = 0.5;  // max error after tracking back to the previous frame
  // Drift correction: every frame-to-frame result is only the start of an affine alignment
  // of the track's reference patch (reference_window_px wide, sampled where the track was anchored), so
  // long tracks stay on their surface point instead of wandering off it as the patch deforms
  // (lic-sim V1_01: 0.96 -> 0.13 px median after 20-39 frames, docs/vio-tuning.md). When the
  // patch no longer matches (correction beyond reference_max_shift_px, ZNCC below
  // reference_min_zncc: occlusion, strong viewpoint change) the track is re-anchored at its
  // frame-to-frame position and continues from there.
  bool refine_to_reference = true;
  int reference_window_px = 11;  // patch side (odd); smaller than window_px: cost, bench_vision
  double reference_max_shift_px = 2.0;
  double reference_min_zncc = 0.85;
  double ransac_threshold_px = 1.0;  // Sampson distance, converted with the focal length
  double ransac_confidence = 0.99;
  bool subpixel_corners = true;  // refine new corners (cornerSubPix)
  // Equalize each frame's histogram before tracking: KLT assumes constant brightness, which
  // auto-exposure breaks. Off by default: per-frame remaps differ slightly, so KLT iterates
  // longer (bench_vision: +0.6 to +2.6 ms CPU per 752x480 frame at 200 features).
  bool equalize_histogram = false;
  // Optional static mask, the image's size: 0 = never use (vehicle body, lens housing, a
  // rigidly attached sensor), other values = usable. No corner starts there, and a track
  // that moves into it ends.
  GrayImage mask;
};

// Why a frame or feature was dropped; cumulative counts in TrackerCounters.
struct TrackerCounters {
  std::uint64_t frames = 0;
  std::uint64_t frames_rejected = 0;  // empty, wrong size, malformed buffer, time not increasing
  std::uint64_t lost_klt = 0;         // KLT did not converge or left the image
  std::uint64_t lost_forward_backward = 0;
  std::uint64_t lost_ransac = 0;
  std::uint64_t lost_undistort = 0;  // pixel outside the invertible part of the distortion
  std::uint64_t lost_crowded = 0;    // two tracks converged closer than min_distance
  std::uint64_t lost_masked = 0;     // moved into the static mask
  std::uint64_t detected = 0;        // new tracks started
  std::uint64_t reference_aligned = 0;     // observations corrected to their reference patch
  std::uint64_t reference_reanchored = 0;  // patch no longer matched: new reference taken
};

struct TrackedFeature {
  TrackId id = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector2d uv_norm = Eigen::Vector2d::Zero();
  int age = 0;  // frames tracked before this one (0 = newly detected)
};

enum class FrameStatus { Ok, Empty, SizeMismatch, MalformedBuffer, TimeNotIncreasing, WrongCamera };
std::string_view to_string(FrameStatus status);

struct FrameResult {
  FrameStatus status = FrameStatus::Ok;
  std::vector<TrackedFeature> features;  // in the frame just processed, ids ascending
  int tracked = 0;                       // continued from the previous frame
  int detected = 0;                      // new this frame
  bool ok() const { return status == FrameStatus::Ok; }
};

class KltTracker {
 public:
  // Throws std::invalid_argument for out-of-range options.
  explicit KltTracker(const CameraModel& camera, const TrackerOptions& options = {});
  ~KltTracker();
  KltTracker(KltTracker&&) noexcept;
  KltTracker& operator=(KltTracker&&) noexcept;
  KltTracker(const KltTracker&) = delete;
  KltTracker& operator=(const KltTracker&) = delete;

  // Tracks the previous frame's features into image (taken at time t, s), detects new ones,
  // and appends every surviving observation to database at time t. t is the key the
  // estimator uses for this frame's clone (CameraFrame::stamp.seconds(), camera clock on the
  // host base); it must increase from frame to frame. A rejected frame
  // (see FrameStatus) changes neither the tracker nor the database.
  FrameResult track(const GrayImage& image, double t, FeatureDatabase& database);
  // The same for a driver frame: t = frame.stamp.seconds(); a frame from another camera than
  // options.camera_id is rejected (WrongCamera).
  FrameResult track(const CameraFrame& frame, FeatureDatabase& database);

  // Optional motion prior for the next track() call: the rotation R_CprevtoCcurr predicted
  // from the gyroscope. KLT then starts from the rotated positions, which keeps fast turns
  // inside the pyramid's capture range.
  void set_rotation_prior(const Eigen::Matrix3d& R_CprevToCcurr);

  const TrackerCounters& counters() const;
  const TrackerOptions& options() const;
  // Forgets every feature (e.g. after a long gap); the database is untouched.
  void reset();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// OpenCV's internal worker pool is process-wide; 1 runs all vision work on the calling thread
// (what the real-time loop and the benchmarks want: one core, no hidden threads).
void set_vision_threads(int threads);

}  // namespace licd::vision
