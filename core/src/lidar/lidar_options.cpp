// YAML for the LiDAR front end through the same schema walker as parse_estimator_config: a flat schema of
// dotted keys with ranges; unknown keys, wrong types and out-of-range values are errors.
#include "lidar_options_schema.hpp"

#include <yaml-cpp/yaml.h>

namespace licd::lidar {

using estimator::config_schema::Field;

std::vector<Field> lidar_option_fields(LidarOptions& o, const std::string& prefix, bool filter_level_keys) {
  std::vector<Field> f = {
      {"deskew.min_range_m", &o.deskew.min_range_m, 0, 1000, "m", "closer points are dropped"},
      {"deskew.max_range_m", &o.deskew.max_range_m, 0.1, 1000, "m", "farther points are dropped"},
      {"deskew.grid_step_s", &o.deskew.grid_step_s, 1e-6, 0.1, "s", "pose grid over the sweep"},
      {"extraction.neighbours", &o.extraction.neighbours, 1, 50, "-", "curvature neighbours per side"},
      {"extraction.regions_per_ring", &o.extraction.regions_per_ring, 1, 360, "-", "sub-regions of a ring"},
      {"extraction.max_points_per_region", &o.extraction.max_points_per_region, 1, 10000, "-", "flattest points kept"},
      {"extraction.curvature_threshold", &o.extraction.curvature_threshold, 0, 10, "-", "LOAM curvature limit"},
      {"extraction.occlusion_ratio", &o.extraction.occlusion_ratio, 0, 10, "-", "depth jump marking occlusion"},
      {"extraction.parallel_beam_ratio", &o.extraction.parallel_beam_ratio, 0, 10, "-", "neighbour gap marking a grazing beam"},
      {"extraction.suppression", &o.extraction.suppression, 0, 50, "-", "neighbours suppressed per selection"},
      {"tracking.max_match_distance_m", &o.tracking.max_match_distance_m, 1e-3, 100, "m", "max distance among i, j, k, l"},
      {"tracking.min_patch_side_m", &o.tracking.min_patch_side_m, 0, 10, "m", "min distance of k, l from j"},
      {"tracking.max_plane_distance_m", &o.tracking.max_plane_distance_m, 1e-4, 10, "m", "max distance of i from the patch"},
      {"tracking.max_queries_per_track", &o.tracking.max_queries_per_track, 1, 100, "-", "points projected per track"},
      {"tracking.max_tracks", &o.tracking.max_tracks, 0, 100000, "-", "tracks kept"},
      {"tracking.max_new_tracks_per_frame", &o.tracking.max_new_tracks_per_frame, 0, 100000, "-", "seeds per sweep"},
      {"tracking.normal_chi2_multiplier", &o.tracking.normal_chi2_multiplier, 0.01, 1000, "-", "scales the normal test"},
      {"tracking.slam_point_gate_sigma", &o.tracking.slam_point_gate_sigma, 0.1, 100, "-", "SLAM track points off the plane, sigmas"},
      {"update.chi2_multiplier", &o.update.chi2_multiplier, 0.01, 1000, "-", "scales the 95% threshold"},
      {"update.min_track_frames", &o.update.min_track_frames, 2, 100, "-", "shorter tracks are not used"},
      {"update.max_msckf_planes", &o.update.max_msckf_planes, 0, 10000, "-", "MSCKF planes per scan"},
      {"update.slam_min_angle_deg", &o.update.slam_min_angle_deg, 0, 90, "deg", "new SLAM plane normal separation"},
      {"update.max_plane_rms_m", &o.update.max_plane_rms_m, 1e-5, 10, "m", "fitted plane point RMS limit"},
      {"update.merge_coplanar_chi2", &o.update.merge_coplanar_chi2, 0, 1e6, "-", "joint-fit chi2 (3 dof) for one MSCKF plane; 0: off"},
      {"update.attach_to_slam_planes", &o.update.attach_to_slam_planes, 0, 0, "-", "MSCKF planes on a SLAM plane update it"},
      {"update.remove_unmeasured_translations", &o.update.remove_unmeasured_translations, 0, 0, "-", "translations no normal of the scan spans are not updated"},
      {"update.min_anchor_distance_m", &o.update.min_anchor_distance_m, 0, 100, "m", "SLAM plane anchor to plane, min"},
      {"update.range_noise", &o.update.range_noise, 0, 0, "-", "point noise along the ray (else isotropic)"},
      {"update.min_point_noise_m", &o.update.min_point_noise_m, 1e-6, 10, "m", "floor of the point-to-plane noise"},
      {"update.marginalize_oldest_clone", &o.update.marginalize_oldest_clone, 0, 0, "-", "updater keeps the window"},
      {"update.time_offset_model", &o.update.time_offset_model, 0, 0, "-", "clone_jacobian | feature_velocity"},
  };
  if (filter_level_keys) {
    f.push_back({"tracking.point_sigma_m", &o.tracking.point_sigma_m, 1e-5, 10, "m", "point noise of the normal test"});
    f.push_back({"update.point_noise_m", &o.update.point_noise_m, 1e-5, 10, "m", "1-sigma of a LiDAR point"});
    f.push_back({"update.max_slam_planes", &o.update.max_slam_planes, 0, 1000, "-", "SLAM planes in the state"});
    f.push_back({"update.max_clones", &o.update.max_clones, 2, 100, "-", "LiDAR window"});
    f.push_back({"update.use_fej", &o.update.use_fej, 0, 0, "-", "first-estimates Jacobians"});
  }
  for (Field& field : f) field.key = prefix + field.key;
  return f;
}

void check_lidar_options(const LidarOptions& o, const std::string& prefix) {
  if (o.deskew.min_range_m >= o.deskew.max_range_m) {
    estimator::config_schema::fail(prefix + "deskew.max_range_m", "must exceed " + prefix + "deskew.min_range_m");
  }
}

LidarOptionsResult parse_lidar_options(const std::string& yaml_text) {
  LidarOptionsResult result;
  result.error = estimator::config_schema::read_document(yaml_text, [&result](const YAML::Node& root) {
    if (!root.IsNull()) estimator::config_schema::walk(root, lidar_option_fields(result.options, "", true));
    check_lidar_options(result.options, "");
  });
  result.ok = result.error.empty();
  if (!result.ok) result.options = LidarOptions{};
  return result;
}

}  // namespace licd::lidar
