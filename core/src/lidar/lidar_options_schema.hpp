#pragma once
// Internal to licd_core: the LiDAR front-end keys, shared by parse_lidar_options (keys at the
// top level) and parse_estimator_config (the same keys under `lidar.`), so there is one schema.
#include <string>
#include <vector>

#include "licd/core/lidar/lidar_updater.hpp"
#include "../estimator/config_schema.hpp"

namespace licd::lidar {

// Keys of `o` under `prefix` ("" or "lidar."). With `filter_level_keys` false the keys the
// estimator sets from its own fields (point noise, window, SLAM planes, FEJ) are left out.
std::vector<estimator::config_schema::Field> lidar_option_fields(LidarOptions& o, const std::string& prefix,
                                                                 bool filter_level_keys);

// Cross-key checks; throws a config::ConfigError naming the key (with `prefix`).
void check_lidar_options(const LidarOptions& o, const std::string& prefix);

}  // namespace licd::lidar
