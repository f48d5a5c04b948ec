#include "licd/vision/klt_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "corner_grid.hpp"
#include "reference_patch.hpp"

namespace licd::vision {

namespace {

struct LiveFeature {
  TrackId id = 0;
  cv::Point2f pixel;
  Eigen::Vector2d uv_norm = Eigen::Vector2d::Zero();
  int age = 0;
  // Where the track is anchored (shared: LiveFeature is copied from frame to frame); null
  // when drift correction is off or the corner's patch could not anchor.
  std::shared_ptr<const detail::ReferencePatch> reference;
  Eigen::Matrix2f A_reference = Eigen::Matrix2f::Identity();  // patch deformation since then
};

FrameStatus check_image(const GrayImage& image, const CameraIntrinsics& in) {
  if (image.empty()) return FrameStatus::Empty;
  if (image.width != in.width || image.height != in.height) return FrameStatus::SizeMismatch;
  const auto needed =
      static_cast<std::size_t>(image.stride) * static_cast<std::size_t>(image.height - 1) +
      static_cast<std::size_t>(image.width);
  if (image.stride < image.width || image.pixels->size() < needed)
    return FrameStatus::MalformedBuffer;
  return FrameStatus::Ok;
}

// A read-only cv::Mat over the frame's pixels (no copy). OpenCV's API is not const-correct:
// the cast is safe because the tracker only reads through this header.
cv::Mat view_of(const GrayImage& image) {
  return cv::Mat(image.height, image.width, CV_8UC1,
                 const_cast<std::uint8_t*>(image.pixels->data()),  // NOLINT: read-only use
                 static_cast<std::size_t>(image.stride));
}

bool inside(const cv::Point2f& p, int width, int height, int border) {
  return p.x >= static_cast<float>(border) && p.y >= static_cast<float>(border) &&
         p.x <= static_cast<float>(width - 1 - border) &&
         p.y <= static_cast<float>(height - 1 - border);
}

Eigen::Vector2d to_eigen(const cv::Point2f& p) { return {p.x, p.y}; }

}  // namespace

std::string_view to_string(FrameStatus status) {
  switch (status) {
    case FrameStatus::Ok:
      return "ok";
    case FrameStatus::Empty:
      return "empty image";
    case FrameStatus::SizeMismatch:
      return "image size differs from the calibration";
    case FrameStatus::MalformedBuffer:
      return "pixel buffer smaller than stride x height";
    case FrameStatus::TimeNotIncreasing:
      return "frame time not after the previous frame";
    case FrameStatus::WrongCamera:
      return "frame from another camera";
  }
  return "unknown";
}

void set_vision_threads(int threads) { cv::setNumThreads(std::max(0, threads)); }

namespace {
void validate(const TrackerOptions& o) {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("TrackerOptions: ") + what);
  };
  require(o.max_features > 0, "max_features must be positive");
  require(o.grid_cols > 0 && o.grid_rows > 0, "grid_cols and grid_rows must be positive");
  require(o.min_distance_px >= 1, "min_distance_px must be at least 1");
  require(o.fast_threshold > 0 && o.fast_threshold < 256, "fast_threshold must be in 1..255");
  require(o.min_fast_threshold > 0 && o.min_fast_threshold <= o.fast_threshold,
          "min_fast_threshold must be in 1..fast_threshold");
  require(o.border_px >= 0, "border_px must not be negative");
  require(o.pyramid_levels >= 0 && o.pyramid_levels <= 8, "pyramid_levels must be in 0..8");
  require(o.window_px >= 5 && o.window_px % 2 == 1, "window_px must be odd and at least 5");
  require(o.klt_max_iterations > 0 && o.klt_epsilon > 0, "KLT criteria must be positive");
  require(o.forward_backward_px > 0, "forward_backward_px must be positive");
  require(o.ransac_threshold_px > 0, "ransac_threshold_px must be positive");
  require(o.ransac_confidence > 0 && o.ransac_confidence < 1, "ransac_confidence must be in (0,1)");
  require(o.reference_max_shift_px > 0, "reference_max_shift_px must be positive");
  require(o.reference_window_px >= 5 && o.reference_window_px % 2 == 1,
          "reference_window_px must be odd and at least 5");
  require(o.reference_min_zncc > -1 && o.reference_min_zncc < 1,
          "reference_min_zncc must be in (-1,1)");
}

// The mask as a cv::Mat (empty when unused); throws when it does not fit the camera.
cv::Mat mask_of(const TrackerOptions& o, const CameraIntrinsics& in) {
  if (o.mask.empty()) return {};
  if (check_image(o.mask, in) != FrameStatus::Ok) {
    throw std::invalid_argument("TrackerOptions: mask must be a valid image of the camera's size");
  }
  return view_of(o.mask);
}
}  // namespace

struct KltTracker::Impl {
  Impl(const CameraModel& cam, const TrackerOptions& opt) : camera(cam), options(opt) {
    validate(options);
    mask = mask_of(options, camera.intrinsics());
    patch_options.half_window = options.reference_window_px / 2;
    patch_options.max_shift_px = options.reference_max_shift_px;
    patch_options.min_zncc = options.reference_min_zncc;
  }
  bool masked(const cv::Point2f& p) const {
    if (mask.empty()) return false;
    return mask.at<std::uint8_t>(cvRound(p.y), cvRound(p.x)) == 0;
  }

  FrameResult track(const GrayImage& image, double t, FeatureDatabase& database);
  void track_into(const cv::Mat& image, std::vector<LiveFeature>& features);
  void align_to_reference(const cv::Mat& image, LiveFeature& feature);
  std::shared_ptr<const detail::ReferencePatch> anchor(const cv::Mat& image,
                                                       const cv::Point2f& pixel) const;
  void reject_outliers(std::vector<LiveFeature>& previous, std::vector<LiveFeature>& current);
  void remove_crowded(std::vector<LiveFeature>& features);
  void detect(const cv::Mat& image, std::vector<LiveFeature>& features);
  std::vector<cv::Point2f> predicted_positions() const;

  CameraModel camera;
  TrackerOptions options;
  TrackerCounters counters;
  detail::PatchAlignOptions patch_options;
  std::vector<cv::Mat> previous_pyramid, current_pyramid;  // reused buffers, swapped each frame
  cv::Mat equalized;  // reused buffer when options.equalize_histogram
  cv::Mat mask;       // views options.mask (kept alive by the options' shared pixels)
  std::vector<LiveFeature> live;
  detail::MinDistanceGrid min_distance_grid;
  std::optional<Eigen::Matrix3d> R_CprevToCcurr;
  double last_t = -std::numeric_limits<double>::infinity();
  bool has_previous = false;
  TrackId next_id = 1;
};

// Starting guesses for KLT: the previous positions, or rotated by the gyro prior.
std::vector<cv::Point2f> KltTracker::Impl::predicted_positions() const {
  std::vector<cv::Point2f> guess;
  guess.reserve(live.size());
  for (const auto& f : live) {
    cv::Point2f p = f.pixel;
    if (R_CprevToCcurr) {
      const Eigen::Vector3d bearing =
          *R_CprevToCcurr * Eigen::Vector3d(f.uv_norm.x(), f.uv_norm.y(), 1);
      if (const auto px = camera.project(bearing))
        p = cv::Point2f(static_cast<float>(px->x()), static_cast<float>(px->y()));
    }
    guess.push_back(p);
  }
  return guess;
}

// Forward KLT previous -> current; survivors are tracked back and must return to where they
// began (forward-backward check). Then undistortion and the epipolar RANSAC.
void KltTracker::Impl::track_into(const cv::Mat& image, std::vector<LiveFeature>& current) {
  current.clear();
  if (live.empty()) return;
  std::vector<cv::Point2f> previous_points(live.size());
  for (std::size_t i = 0; i < live.size(); ++i) previous_points[i] = live[i].pixel;
  std::vector<cv::Point2f> current_points = predicted_positions();
  std::vector<std::uint8_t> ok;
  std::vector<float> error;
  const cv::Size window(options.window_px, options.window_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                  options.klt_max_iterations, options.klt_epsilon);
  constexpr double kMinEigen = 1e-4;
  cv::calcOpticalFlowPyrLK(previous_pyramid, current_pyramid, previous_points, current_points, ok,
                           error, window, options.pyramid_levels, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW, kMinEigen);
  const int w = camera.intrinsics().width, h = camera.intrinsics().height;
  std::vector<std::size_t> forward;  // indices into live that survived the forward pass
  for (std::size_t i = 0; i < live.size(); ++i) {
    if (!ok[i] || !inside(current_points[i], w, h, options.border_px)) {
      ++counters.lost_klt;
    } else if (masked(current_points[i])) {
      ++counters.lost_masked;
    } else {
      forward.push_back(i);
    }
  }
  if (forward.empty()) return;
  std::vector<cv::Point2f> there(forward.size()), back(forward.size());
  for (std::size_t k = 0; k < forward.size(); ++k) {
    there[k] = current_points[forward[k]];
    back[k] = previous_points[forward[k]];
  }
  cv::calcOpticalFlowPyrLK(current_pyramid, previous_pyramid, there, back, ok, error, window,
                           options.pyramid_levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW,
                           kMinEigen);
  const auto fb_max_sq =
      static_cast<float>(options.forward_backward_px * options.forward_backward_px);
  std::vector<LiveFeature> kept_previous;
  for (std::size_t k = 0; k < forward.size(); ++k) {
    const LiveFeature& f = live[forward[k]];
    const cv::Point2f d = back[k] - f.pixel;
    if (!ok[k] || !(d.dot(d) <= fb_max_sq)) {
      ++counters.lost_forward_backward;
      continue;
    }
    LiveFeature next{f.id, there[k], Eigen::Vector2d::Zero(), f.age + 1, f.reference,
                     f.A_reference};
    align_to_reference(image, next);
    const auto uv = camera.try_undistort(to_eigen(next.pixel));
    if (!uv) {
      ++counters.lost_undistort;
      continue;
    }
    next.uv_norm = *uv;
    kept_previous.push_back(f);
    current.push_back(std::move(next));
  }
  reject_outliers(kept_previous, current);
}

std::shared_ptr<const detail::ReferencePatch> KltTracker::Impl::anchor(
    const cv::Mat& image, const cv::Point2f& pixel) const {
  if (!options.refine_to_reference) return nullptr;
  auto patch = detail::ReferencePatch::take(image, pixel, patch_options);
  if (!patch) return nullptr;
  return std::make_shared<const detail::ReferencePatch>(std::move(*patch));
}

// Drift correction: the frame-to-frame result is only the starting guess for aligning the
// reference patch; a patch that no longer matches is replaced by one at the guess.
void KltTracker::Impl::align_to_reference(const cv::Mat& image, LiveFeature& feature) {
  if (!options.refine_to_reference) return;
  if (feature.reference) {
    const detail::PatchWarp guess{feature.pixel, feature.A_reference};
    if (const auto w = feature.reference->align(image, guess, patch_options)) {
      feature.pixel = w->centre;
      feature.A_reference = w->A;
      ++counters.reference_aligned;
      return;
    }
    ++counters.reference_reanchored;
  }
  feature.reference = anchor(image, feature.pixel);
  feature.A_reference.setIdentity();
}

// Correspondences must share one epipolar geometry (static scene): RANSAC drops the rest.
void KltTracker::Impl::reject_outliers(std::vector<LiveFeature>& previous,
                                       std::vector<LiveFeature>& current) {
  std::vector<Eigen::Vector2d> uv_previous, uv_current;
  for (std::size_t i = 0; i < current.size(); ++i) {
    uv_previous.push_back(previous[i].uv_norm);
    uv_current.push_back(current[i].uv_norm);
  }
  EpipolarRansacOptions ransac;
  const auto& in = camera.intrinsics();
  ransac.threshold = options.ransac_threshold_px / std::max(in.fx, in.fy);
  ransac.confidence = options.ransac_confidence;
  const auto inlier = epipolar_inliers(uv_previous, uv_current, ransac);
  std::size_t k = 0;
  for (std::size_t i = 0; i < current.size(); ++i) {
    if (inlier[i]) current[k++] = current[i];
  }
  counters.lost_ransac += current.size() - k;
  current.resize(k);
}

// Tracks that slid onto each other carry the same information: keep the oldest.
void KltTracker::Impl::remove_crowded(std::vector<LiveFeature>& features) {
  std::stable_sort(features.begin(), features.end(),
                   [](const LiveFeature& a, const LiveFeature& b) { return a.age > b.age; });
  const auto& in = camera.intrinsics();
  min_distance_grid.reset(in.width, in.height, options.min_distance_px);
  std::size_t k = 0;
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (!min_distance_grid.is_free(features[i].pixel)) continue;
    min_distance_grid.add(features[i].pixel);
    features[k++] = features[i];
  }
  counters.lost_crowded += features.size() - k;
  features.resize(k);
}

// New FAST corners in every grid cell below its quota, away from existing features.
void KltTracker::Impl::detect(const cv::Mat& image, std::vector<LiveFeature>& features) {
  const int budget = options.max_features - static_cast<int>(features.size());
  if (budget <= 0) return;
  detail::DetectionGrid grid;
  grid.cols = std::max(1, options.grid_cols);
  grid.rows = std::max(1, options.grid_rows);
  grid.cell_width = std::max(1, image.cols / grid.cols);
  grid.cell_height = std::max(1, image.rows / grid.rows);
  grid.quota = (options.max_features + grid.cols * grid.rows - 1) / (grid.cols * grid.rows);
  std::vector<int> count(static_cast<std::size_t>(grid.cols * grid.rows), 0);
  for (const auto& f : features) ++count[static_cast<std::size_t>(grid.cell_of(f.pixel))];

  std::vector<cv::Point2f> fresh;
  for (int cy = 0; cy < grid.rows; ++cy) {
    for (int cx = 0; cx < grid.cols; ++cx) {
      const int wanted = grid.quota - count[static_cast<std::size_t>(cy * grid.cols + cx)];
      if (wanted <= 0) continue;
      const auto corners = detail::detect_in_cell(
          image, grid.cell_rect(cx, cy, image.cols, image.rows), options.border_px,
          options.fast_threshold, options.min_fast_threshold, wanted);
      int accepted = 0;
      for (const auto& kp : corners) {
        if (accepted == wanted || static_cast<int>(fresh.size()) == budget) break;
        if (masked(kp.pt) || !min_distance_grid.is_free(kp.pt)) continue;
        min_distance_grid.add(kp.pt);
        fresh.push_back(kp.pt);
        ++accepted;
      }
    }
  }
  if (fresh.empty()) return;
  if (options.subpixel_corners) {
    cv::cornerSubPix(image, fresh, cv::Size(3, 3), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.01));
    // Refinement moves corners by up to the window: check the minimum distance again.
    const auto& in = camera.intrinsics();
    min_distance_grid.reset(in.width, in.height, options.min_distance_px);
    for (const auto& f : features) min_distance_grid.add(f.pixel);
  }
  for (const auto& p : fresh) {
    if (!inside(p, image.cols, image.rows, options.border_px) || masked(p)) continue;
    if (options.subpixel_corners && !min_distance_grid.is_free(p)) continue;
    const auto uv = camera.try_undistort(to_eigen(p));
    if (!uv) continue;  // outside the invertible part of the lens model: never start a track
    if (options.subpixel_corners) min_distance_grid.add(p);
    features.push_back({next_id++, p, *uv, 0, anchor(image, p), Eigen::Matrix2f::Identity()});
    ++counters.detected;
  }
}

FrameResult KltTracker::Impl::track(const GrayImage& image, double t, FeatureDatabase& database) {
  FrameResult result;
  result.status = check_image(image, camera.intrinsics());
  if (result.ok() && !(t > last_t && std::isfinite(t)))
    result.status = FrameStatus::TimeNotIncreasing;
  if (!result.ok()) {
    ++counters.frames_rejected;
    return result;
  }
  ++counters.frames;
  cv::Mat frame = view_of(image);
  if (options.equalize_histogram) {
    cv::equalizeHist(frame, equalized);
    frame = equalized;
  }
  const cv::Size window(options.window_px, options.window_px);
  cv::buildOpticalFlowPyramid(frame, current_pyramid, window, options.pyramid_levels, true);

  std::vector<LiveFeature> current;
  if (has_previous) track_into(frame, current);
  R_CprevToCcurr.reset();  // a prior applies to one frame only
  remove_crowded(current);
  result.tracked = static_cast<int>(current.size());
  detect(frame, current);
  result.detected = static_cast<int>(current.size()) - result.tracked;

  std::sort(current.begin(), current.end(),
            [](const LiveFeature& a, const LiveFeature& b) { return a.id < b.id; });
  for (const auto& f : current) {
    FeatureObservation obs{t, options.camera_id, to_eigen(f.pixel), f.uv_norm};
    database.add(f.id, obs);
    result.features.push_back({f.id, obs.pixel, f.uv_norm, f.age});
  }
  live = std::move(current);
  std::swap(previous_pyramid, current_pyramid);
  last_t = t;
  has_previous = true;
  return result;
}

KltTracker::KltTracker(const CameraModel& camera, const TrackerOptions& options)
    : impl_(std::make_unique<Impl>(camera, options)) {}
KltTracker::~KltTracker() = default;
KltTracker::KltTracker(KltTracker&&) noexcept = default;
KltTracker& KltTracker::operator=(KltTracker&&) noexcept = default;

FrameResult KltTracker::track(const GrayImage& image, double t, FeatureDatabase& database) {
  return impl_->track(image, t, database);
}
FrameResult KltTracker::track(const CameraFrame& frame, FeatureDatabase& database) {
  if (frame.camera_id != impl_->options.camera_id) {
    ++impl_->counters.frames_rejected;
    FrameResult result;
    result.status = FrameStatus::WrongCamera;
    return result;
  }
  return impl_->track(frame.image, frame.stamp.seconds(), database);
}
void KltTracker::set_rotation_prior(const Eigen::Matrix3d& R_CprevToCcurr) {
  if (R_CprevToCcurr.allFinite()) impl_->R_CprevToCcurr = R_CprevToCcurr;
}
const TrackerCounters& KltTracker::counters() const { return impl_->counters; }
const TrackerOptions& KltTracker::options() const { return impl_->options; }
void KltTracker::reset() {
  impl_->live.clear();
  impl_->has_previous = false;
}

}  // namespace licd::vision
