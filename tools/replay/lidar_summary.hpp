#pragma once
// lic-replay's per-scan LiDAR update figures, summed over the run and printed at the end.
#include <cstdint>
#include <cstdio>
#include <vector>

#include "licd/core/lidar/lidar_updater.hpp"

namespace licd::replay {

struct LidarUpdateSummary {
  std::uint64_t scans = 0, processed = 0, msckf_planes = 0, slam_planes_used = 0;
  std::uint64_t slam_planes_inserted = 0, msckf_rejected_chi2 = 0, update_rows = 0;
  std::uint64_t unmeasured_translations = 0;
  std::uint64_t msckf_tracks = 0, slam_attached_tracks = 0;
  double cpu_ms = 0.0;
  void add(const std::vector<lidar::LidarUpdateStats>& stats);
  void print(std::FILE* f) const;
};

}  // namespace licd::replay
