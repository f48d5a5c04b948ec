// KltTracker on rendered images with known homography motion, and its unhappy paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

#include "licd/vision/klt_tracker.hpp"
#include "synthetic_scene.hpp"

namespace {

using licd::FeatureDatabase;
using licd::GrayImage;
using licd::vision::FrameStatus;
using licd::vision::KltTracker;
using licd::vision::TrackerOptions;

const cv::Size kImage(752, 480);
const cv::Size kTexture(1100, 760);

licd::CameraModel pinhole() {
  licd::CameraIntrinsics in;
  in.width = kImage.width;
  in.height = kImage.height;
  in.fx = in.fy = 460;
  in.cx = 376;
  in.cy = 240;
  return licd::CameraModel(in);
}

// Frame k of a smooth sequence: drifting, turning, zooming, slightly tilting.
cv::Matx33d motion(int k) {
  return licd::testing::homography(0.004 * k, 1 + 0.003 * k, 3.0 * k, 1.5 * k, 2e-6 * k, kImage,
                                   kTexture);
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

GrayImage uniform_image(std::uint8_t value) {
  return licd::testing::to_gray_image(cv::Mat(kImage, CV_8UC1, cv::Scalar(value)));
}

TEST(KltTracker, FollowsCornersOfAMovingPlaneToSubpixelAccuracy) {
  const cv::Mat texture = licd::testing::make_texture(kTexture.width, kTexture.height, 7);
  KltTracker tracker(pinhole());
  FeatureDatabase db;
  std::map<licd::TrackId, Eigen::Vector2d> previous;
  std::vector<double> errors;
  for (int k = 0; k < 12; ++k) {
    const auto image =
        licd::testing::to_gray_image(licd::testing::render(texture, motion(k), kImage));
    const auto result = tracker.track(image, 0.05 * k, db);
    ASSERT_TRUE(result.ok());
    if (k > 0) {
      EXPECT_GT(result.tracked, 150) << "frame " << k;
    }
    const cv::Matx33d H_prevToCurr = k > 0 ? motion(k) * motion(k - 1).inv() : cv::Matx33d::eye();
    std::map<licd::TrackId, Eigen::Vector2d> current;
    for (const auto& f : result.features) {
      current[f.id] = f.pixel;
      if (f.age == 0) continue;
      const auto& p = previous.at(f.id);
      const cv::Point2d truth = licd::testing::apply(H_prevToCurr, {p.x(), p.y()});
      errors.push_back(std::hypot(f.pixel.x() - truth.x, f.pixel.y() - truth.y));
    }
    previous = std::move(current);
  }
  ASSERT_GT(errors.size(), 1500u);
  std::printf("KLT error over %zu tracks: median %.3f px, 95%% %.3f px, max %.3f px\n",
              errors.size(), percentile(errors, 0.5), percentile(errors, 0.95),
              percentile(errors, 1.0));
  EXPECT_LT(percentile(errors, 0.5), 0.1);
  EXPECT_LT(percentile(errors, 0.95), 0.3);
  // Tracks persist: most of the first frame's features are still alive after 11 frames.
  EXPECT_GT(db.tracks_longer_than(10).size(), 100u);
}

TEST(KltTracker, SpreadsFeaturesOverTheImageAtTheMinimumDistance) {
  const cv::Mat texture = licd::testing::make_texture(kTexture.width, kTexture.height, 11);
  TrackerOptions options;
  KltTracker tracker(pinhole(), options);
  FeatureDatabase db;
  const auto image =
      licd::testing::to_gray_image(licd::testing::render(texture, motion(0), kImage));
  const auto result = tracker.track(image, 0, db);
  ASSERT_TRUE(result.ok());
  EXPECT_GE(result.detected, options.max_features * 9 / 10);
  EXPECT_LE(result.detected, options.max_features);
  std::set<int> cells;
  for (const auto& f : result.features) {
    cells.insert(static_cast<int>(f.pixel.x()) / (kImage.width / options.grid_cols) +
                 options.grid_cols *
                     (static_cast<int>(f.pixel.y()) / (kImage.height / options.grid_rows)));
    EXPECT_GE(f.pixel.x(), options.border_px);
    EXPECT_LE(f.pixel.y(), kImage.height - 1 - options.border_px);
    for (const auto& g : result.features) {
      if (g.id != f.id) {
        EXPECT_GE((f.pixel - g.pixel).norm(), options.min_distance_px - 1.5);
      }
    }
  }
  EXPECT_EQ(static_cast<int>(cells.size()), options.grid_cols * options.grid_rows);
  EXPECT_EQ(db.size(), result.features.size());
}

TEST(KltTracker, BlankAndDarkImagesGiveNoFeaturesAndTrackingRecovers) {
  KltTracker tracker(pinhole());
  FeatureDatabase db;
  for (std::uint8_t value : {0, 128, 255}) {
    const auto result = tracker.track(uniform_image(value), 0.1 * value + 0.1, db);
    EXPECT_TRUE(result.ok());
    EXPECT_TRUE(result.features.empty());
  }
  EXPECT_TRUE(db.empty());
  const cv::Mat texture = licd::testing::make_texture(kTexture.width, kTexture.height, 3);
  const auto textured =
      licd::testing::to_gray_image(licd::testing::render(texture, motion(0), kImage));
  EXPECT_GT(tracker.track(textured, 30.0, db).detected, 150);
  // Lights out: every track is lost, counted, and nothing is invented.
  const auto dark = tracker.track(uniform_image(0), 30.1, db);
  EXPECT_TRUE(dark.features.empty());
  EXPECT_GT(tracker.counters().lost_klt + tracker.counters().lost_forward_backward, 150u);
  EXPECT_EQ(db.tracks_lost(30.1).size(), db.size());
}

TEST(KltTracker, RejectsBadFramesWithoutTouchingTheDatabase) {
  KltTracker tracker(pinhole());
  FeatureDatabase db;
  const cv::Mat texture = licd::testing::make_texture(kTexture.width, kTexture.height, 5);
  const auto good = licd::testing::to_gray_image(licd::testing::render(texture, motion(0), kImage));
  ASSERT_TRUE(tracker.track(good, 1.0, db).ok());
  const auto observations = db.observation_count();

  EXPECT_EQ(tracker.track(GrayImage{}, 2.0, db).status, FrameStatus::Empty);
  const auto small = licd::testing::to_gray_image(cv::Mat(240, 376, CV_8UC1, cv::Scalar(9)));
  EXPECT_EQ(tracker.track(small, 2.0, db).status, FrameStatus::SizeMismatch);
  GrayImage truncated = good;
  truncated.pixels = std::make_shared<std::vector<std::uint8_t>>(good.pixels->begin(),
                                                                 good.pixels->begin() + 1000);
  EXPECT_EQ(tracker.track(truncated, 2.0, db).status, FrameStatus::MalformedBuffer);
  GrayImage bad_stride = good;
  bad_stride.stride = good.width - 1;
  EXPECT_EQ(tracker.track(bad_stride, 2.0, db).status, FrameStatus::MalformedBuffer);
  EXPECT_EQ(tracker.track(good, 1.0, db).status, FrameStatus::TimeNotIncreasing);
  EXPECT_EQ(tracker.track(good, std::nan(""), db).status, FrameStatus::TimeNotIncreasing);
  EXPECT_EQ(tracker.counters().frames_rejected, 6u);
  EXPECT_EQ(db.observation_count(), observations);

  licd::CameraFrame other_camera;
  other_camera.camera_id = 1;
  other_camera.image = good;
  other_camera.stamp.host_ns = 2'000'000'000;
  EXPECT_EQ(tracker.track(other_camera, db).status, FrameStatus::WrongCamera);
  EXPECT_EQ(tracker.counters().frames_rejected, 7u);
  EXPECT_EQ(db.observation_count(), observations);

  // The tracker state survived: the same image again continues every track.
  licd::CameraFrame frame;
  frame.image = good;
  frame.stamp.host_ns = 2'000'000'000;  // 2.0 s
  const auto again = tracker.track(frame, db);
  ASSERT_TRUE(again.ok());
  ASSERT_FALSE(again.features.empty());
  EXPECT_NE(db.find(again.features.front().id)->at(2.0), nullptr);
  EXPECT_EQ(again.detected + again.tracked, static_cast<int>(again.features.size()));
  EXPECT_GT(again.tracked, 150);
}

TEST(KltTracker, HonoursAStridedImage) {
  const cv::Mat texture = licd::testing::make_texture(kTexture.width, kTexture.height, 13);
  const cv::Mat frame = licd::testing::render(texture, motion(0), kImage);
  cv::Mat padded(kImage.height, kImage.width + 64, CV_8UC1, cv::Scalar(0));
  frame.copyTo(padded(cv::Rect(0, 0, kImage.width, kImage.height)));
  GrayImage strided = licd::testing::to_gray_image(padded);
  strided.width = kImage.width;  // the last 64 bytes of each row are padding
  KltTracker a(pinhole()), b(pinhole());
  FeatureDatabase da, dbb;
  const auto ra = a.track(licd::testing::to_gray_image(frame), 0, da);
  const auto rb = b.track(strided, 0, dbb);
  ASSERT_EQ(ra.features.size(), rb.features.size());
  for (std::size_t i = 0; i < ra.features.size(); ++i) {
    EXPECT_EQ(ra.features[i].pixel, rb.features[i].pixel);
  }
}

// A fast pan (40 px per frame): with the gyro rotation handed in as a prior, KLT starts at the
// right place; without it, the coarsest pyramid level has to catch the whole motion.
int tracked_after_fast_pan(bool with_prior) {
  const cv::Mat texture = licd::testing::make_texture(kTexture.width, kTexture.height, 17);
  const auto camera = pinhole();
  const double f = camera.intrinsics().fx;
  KltTracker tracker(camera);
  FeatureDatabase db;
  const auto first = licd::testing::render(texture, motion(0), kImage);
  EXPECT_TRUE(tracker.track(licd::testing::to_gray_image(first), 0, db).ok());
  // Pure rotation about the camera y axis: H = K R K^-1 on top of the frame-0 mapping.
  const double yaw = 40.0 / f;
  const cv::Matx33d K(f, 0, 376, 0, f, 240, 0, 0, 1);
  const cv::Matx33d R(std::cos(yaw), 0, std::sin(yaw), 0, 1, 0, -std::sin(yaw), 0, std::cos(yaw));
  if (with_prior) {
    Eigen::Matrix3d R_prevToCurr;
    R_prevToCurr << R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2);
    tracker.set_rotation_prior(R_prevToCurr);
  }
  const auto second = licd::testing::render(texture, K * R * K.inv() * motion(0), kImage);
  return tracker.track(licd::testing::to_gray_image(second), 0.05, db).tracked;
}

TEST(KltTracker, RotationPriorKeepsFastTurnsTracked) {
  const int with_prior = tracked_after_fast_pan(true);
  // About a tenth of the features leave the image; most of the rest must be tracked.
  EXPECT_GT(with_prior, 140);
  EXPECT_GT(with_prior, tracked_after_fast_pan(false) + 20);
}

// Auto-exposure halves the brightness between two frames: equalized frames keep the tracks.
TEST(KltTracker, HistogramEqualizationSurvivesAnExposureChange) {
  const cv::Mat texture = licd::testing::make_texture(kTexture.width, kTexture.height, 19);
  const cv::Mat first = licd::testing::render(texture, motion(0), kImage);
  cv::Mat second = licd::testing::render(texture, motion(1), kImage);
  second.convertTo(second, CV_8UC1, 0.5, 10);
  const auto tracked = [&](bool equalize) {
    TrackerOptions options;
    options.equalize_histogram = equalize;
    KltTracker tracker(pinhole(), options);
    FeatureDatabase db;
    tracker.track(licd::testing::to_gray_image(first), 0, db);
    const auto result = tracker.track(licd::testing::to_gray_image(second), 0.05, db);
    // Tracked positions stay accurate (equalization is a monotonic remap of intensities).
    const cv::Matx33d H = motion(1) * motion(0).inv();
    std::vector<double> errors;
    for (const auto& f : result.features) {
      if (f.age == 0) continue;
      const auto* track = db.find(f.id);
      const cv::Point2d truth = licd::testing::apply(
          H, {track->observations.front().pixel.x(), track->observations.front().pixel.y()});
      errors.push_back(std::hypot(f.pixel.x() - truth.x, f.pixel.y() - truth.y));
    }
    if (equalize) {
      // Half the gray levels: coarser than 0.1 px. The affine alignment to the first frame's
      // patch across this nonlinear intensity remap gives 0.32 px (frame-to-frame KLT alone:
      // 0.26 px); over long tracks it is what keeps them on their point.
      EXPECT_LT(percentile(errors, 0.5), 0.35);
    }
    return result.tracked;
  };
  const int with_equalization = tracked(true);
  EXPECT_GT(with_equalization, 150);
  const int without = tracked(false);
  std::printf("exposure change: %d tracked with equalization, %d without\n", with_equalization,
              without);
  EXPECT_GT(with_equalization, without + 20);
}

TEST(KltTracker, StaticMaskKeepsFeaturesOutOfTheMaskedRegion) {
  // Bottom quarter masked (a vehicle's bonnet, say).
  cv::Mat mask(kImage, CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, kImage.height * 3 / 4, kImage.width, kImage.height / 4)).setTo(0);
  TrackerOptions options;
  options.mask = licd::testing::to_gray_image(mask);
  KltTracker tracker(pinhole(), options);
  FeatureDatabase db;
  const cv::Mat texture = licd::testing::make_texture(kTexture.width, kTexture.height, 23);
  // The scene drifts downwards 6 px per frame: tracks slide into the mask and must end there.
  for (int k = 0; k < 15; ++k) {
    const auto H = licd::testing::homography(0, 1, 0, 6.0 * k, 0, kImage, kTexture);
    const auto result = tracker.track(
        licd::testing::to_gray_image(licd::testing::render(texture, H, kImage)), 0.05 * k, db);
    ASSERT_GT(result.features.size(), 100u);
    for (const auto& f : result.features) {
      EXPECT_LT(f.pixel.y(), kImage.height * 3 / 4) << "feature " << f.id << " in the mask";
    }
  }
  EXPECT_GT(tracker.counters().lost_masked, 20u);
  auto wrong_size = options;
  wrong_size.mask = licd::testing::to_gray_image(cv::Mat(10, 10, CV_8UC1, cv::Scalar(255)));
  EXPECT_THROW(KltTracker(pinhole(), wrong_size), std::invalid_argument);
}

// Garbage frames (sensor noise, random sizes of content) never crash or produce non-finite
// or out-of-image output; the bookkeeping stays consistent.
TEST(KltTracker, SurvivesNoiseFrames) {
  KltTracker tracker(pinhole());
  FeatureDatabase db;
  cv::RNG rng(99);
  for (int k = 0; k < 8; ++k) {
    cv::Mat noise(kImage, CV_8UC1);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    if (k % 2) cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
    const auto result = tracker.track(licd::testing::to_gray_image(noise), 0.05 * k, db);
    ASSERT_TRUE(result.ok());
    EXPECT_EQ(result.tracked + result.detected, static_cast<int>(result.features.size()));
    EXPECT_LE(static_cast<int>(result.features.size()), tracker.options().max_features);
    for (const auto& f : result.features) {
      ASSERT_TRUE(f.pixel.allFinite() && f.uv_norm.allFinite());
      EXPECT_GE(f.pixel.x(), 0);
      EXPECT_GE(f.pixel.y(), 0);
      EXPECT_LE(f.pixel.x(), kImage.width - 1);
      EXPECT_LE(f.pixel.y(), kImage.height - 1);
    }
  }
  // Independent noise frames have nothing in common: hardly any track survives a frame.
  const auto& c = tracker.counters();
  EXPECT_GT(c.lost_klt + c.lost_forward_backward + c.lost_ransac, c.detected / 2);
}

// Median distance, over observations at least min_age frames old, between a track and the
// true motion of the pixel it started on (a slow pan, turn and zoom over a plane, 2 gray
// levels of sensor noise per frame as in lic-sim): as the patch deforms, frame-to-frame
// translational KLT wanders off the point it started on.
double long_track_drift(bool refine_to_reference, int frames, int min_age) {
  const cv::Mat texture = licd::testing::make_texture(kTexture.width, kTexture.height, 5);
  TrackerOptions options;
  options.refine_to_reference = refine_to_reference;
  KltTracker tracker(pinhole(), options);
  FeatureDatabase db;
  cv::RNG rng(3);
  const auto slow = [](int k) {
    return licd::testing::homography(0.001 * k, 1 + 0.001 * k, 1.5 * k, 0.7 * k, 0, kImage,
                                     kTexture);
  };
  std::map<licd::TrackId, std::pair<int, cv::Point2d>> first;  // frame and pixel
  std::vector<double> errors;
  for (int k = 0; k < frames; ++k) {
    cv::Mat image = licd::testing::render(texture, slow(k), kImage), noise(kImage, CV_16SC1);
    rng.fill(noise, cv::RNG::NORMAL, 0, 2);
    cv::Mat noisy;
    image.convertTo(noisy, CV_16SC1);
    noisy += noise;
    noisy.convertTo(image, CV_8UC1);  // saturates
    const auto result = tracker.track(licd::testing::to_gray_image(image), 0.1 * k, db);
    EXPECT_TRUE(result.ok());
    for (const auto& f : result.features) {
      if (f.age == 0) first[f.id] = {k, {f.pixel.x(), f.pixel.y()}};
      if (f.age < min_age) continue;
      const auto& [k0, p0] = first.at(f.id);
      const cv::Point2d truth = licd::testing::apply(slow(k) * slow(k0).inv(), p0);
      errors.push_back(std::hypot(f.pixel.x() - truth.x, f.pixel.y() - truth.y));
    }
  }
  EXPECT_GT(errors.size(), 1000u);
  const auto& c = tracker.counters();
  if (refine_to_reference) {
    EXPECT_GT(c.reference_aligned, 20 * c.reference_reanchored);
  } else {
    EXPECT_EQ(c.reference_aligned + c.reference_reanchored, 0u);
  }
  return errors.empty() ? 1e9 : percentile(errors, 0.5);
}

TEST(KltTracker, ReferencePatchAlignmentStopsLongTracksFromDrifting) {
  const double drift_off = long_track_drift(false, 70, 30);
  const double drift_on = long_track_drift(true, 70, 30);
  std::printf("median drift of tracks 30+ frames old: %.3f px frame to frame, %.3f px aligned "
              "to the reference patch\n", drift_off, drift_on);
  EXPECT_LT(drift_on, 0.12);
  EXPECT_LT(drift_on, 0.5 * drift_off);
}

TEST(KltTracker, RejectsInvalidOptions) {
  TrackerOptions options;
  options.window_px = 4;
  EXPECT_THROW(KltTracker(pinhole(), options), std::invalid_argument);
  options = {};
  options.max_features = 0;
  EXPECT_THROW(KltTracker(pinhole(), options), std::invalid_argument);
  options = {};
  options.reference_min_zncc = 1;
  EXPECT_THROW(KltTracker(pinhole(), options), std::invalid_argument);
  options = {};
  options.reference_max_shift_px = 0;
  EXPECT_THROW(KltTracker(pinhole(), options), std::invalid_argument);
  options = {};
  options.reference_window_px = 10;
  EXPECT_THROW(KltTracker(pinhole(), options), std::invalid_argument);
}

}  // namespace
