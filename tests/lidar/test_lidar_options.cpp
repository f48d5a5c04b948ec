#include <gtest/gtest.h>

#include "licd/core/estimator/config.hpp"
#include "licd/core/estimator/estimator.hpp"
#include "licd/core/lidar/lidar_updater.hpp"

namespace licd::lidar {
namespace {

TEST(LidarOptions, EmptyTextGivesDefaults) {
  const auto r = parse_lidar_options("");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.options.update.max_slam_planes, LidarOptions{}.update.max_slam_planes);
}

TEST(LidarOptions, ValuesAreRead) {
  const auto r = parse_lidar_options(
      "extraction:\n  curvature_threshold: 0.01\n  regions_per_ring: 6\n"
      "tracking: {max_match_distance_m: 0.4}\n"
      "update: {use_fej: false, time_offset_model: feature_velocity, max_clones: 5}\n");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_DOUBLE_EQ(r.options.extraction.curvature_threshold, 0.01);
  EXPECT_EQ(r.options.extraction.regions_per_ring, 6);
  EXPECT_DOUBLE_EQ(r.options.tracking.max_match_distance_m, 0.4);
  EXPECT_FALSE(r.options.update.use_fej);
  EXPECT_EQ(r.options.update.time_offset_model, estimator::TimeOffsetModel::kFeatureVelocity);
  EXPECT_EQ(r.options.update.max_clones, 5);
}

TEST(LidarOptions, ErrorsNameTheKey) {
  const auto unknown = parse_lidar_options("extraction: {curvature: 0.1}\n");
  EXPECT_FALSE(unknown.ok);
  EXPECT_NE(unknown.error.find("extraction.curvature"), std::string::npos) << unknown.error;
  const auto range = parse_lidar_options("update: {max_clones: 1}\n");
  EXPECT_FALSE(range.ok);
  EXPECT_NE(range.error.find("update.max_clones"), std::string::npos) << range.error;
  const auto type = parse_lidar_options("tracking: {max_tracks: 2.5}\n");
  EXPECT_FALSE(type.ok);
  EXPECT_NE(type.error.find("integer"), std::string::npos) << type.error;
  const auto model = parse_lidar_options("update: {time_offset_model: magic}\n");
  EXPECT_FALSE(model.ok);
  const auto syntax = parse_lidar_options("update: [\n");
  EXPECT_FALSE(syntax.ok);
  EXPECT_NE(syntax.error.find("YAML"), std::string::npos);
  EXPECT_FALSE(parse_lidar_options("deskew: {min_range_m: 5, max_range_m: 4}\n").ok);
}

// The same keys as a `lidar:` section of the estimator configuration (one schema).
TEST(LidarOptions, EstimatorConfigLidarSectionIsRead) {
  const auto r = estimator::parse_estimator_config(
      "lidar:\n  point_noise_m: 0.02\n  max_clones: 6\n"
      "  extraction: {curvature_threshold: 0.01, regions_per_ring: 6}\n"
      "  tracking: {max_match_distance_m: 0.4}\n"
      "  update: {chi2_multiplier: 2.0, time_offset_model: feature_velocity, range_noise: true,\n"
      "           min_anchor_distance_m: 0.5}\n");
  ASSERT_TRUE(r.ok) << r.error;
  const LidarOptions& fe = r.config.lidar.frontend;
  EXPECT_DOUBLE_EQ(fe.extraction.curvature_threshold, 0.01);
  EXPECT_EQ(fe.extraction.regions_per_ring, 6);
  EXPECT_DOUBLE_EQ(fe.tracking.max_match_distance_m, 0.4);
  EXPECT_DOUBLE_EQ(fe.update.chi2_multiplier, 2.0);
  EXPECT_TRUE(fe.update.range_noise);
  EXPECT_DOUBLE_EQ(fe.update.min_anchor_distance_m, 0.5);
  // The filter-level fields override the front end's copies.
  const LidarOptions opt = estimator::lidar_options_from(r.config);
  EXPECT_DOUBLE_EQ(opt.update.point_noise_m, 0.02);
  EXPECT_DOUBLE_EQ(opt.tracking.point_sigma_m, 0.02);
  EXPECT_EQ(opt.update.max_clones, 6);
  EXPECT_EQ(opt.update.time_offset_model, estimator::TimeOffsetModel::kFeatureVelocity);
  EXPECT_DOUBLE_EQ(opt.extraction.curvature_threshold, 0.01);
}

TEST(LidarOptions, EstimatorConfigLidarSectionErrorsNameTheKey) {
  const auto unknown = estimator::parse_estimator_config("lidar: {extraction: {curvature: 0.1}}\n");
  EXPECT_FALSE(unknown.ok);
  EXPECT_NE(unknown.error.find("lidar.extraction.curvature"), std::string::npos) << unknown.error;
  const auto range = estimator::parse_estimator_config("lidar: {tracking: {max_match_distance_m: -1}}\n");
  EXPECT_FALSE(range.ok);
  EXPECT_NE(range.error.find("lidar.tracking.max_match_distance_m"), std::string::npos) << range.error;
  // Set at the filter level only (lidar.point_noise_m), so not a front-end key here.
  const auto dup = estimator::parse_estimator_config("lidar: {update: {point_noise_m: 0.1}}\n");
  EXPECT_FALSE(dup.ok);
  EXPECT_NE(dup.error.find("lidar.update.point_noise_m"), std::string::npos) << dup.error;
  const auto cross = estimator::parse_estimator_config("lidar: {deskew: {min_range_m: 5, max_range_m: 4}}\n");
  EXPECT_FALSE(cross.ok);
  EXPECT_NE(cross.error.find("lidar.deskew.max_range_m"), std::string::npos) << cross.error;
  bool listed = false;
  for (const auto& k : estimator::estimator_config_keys()) listed |= k.key == "lidar.extraction.neighbours";
  EXPECT_TRUE(listed);
}

}  // namespace
}  // namespace licd::lidar
