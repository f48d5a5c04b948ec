#pragma once
// lic-replay --stats-out STATS.csv: one row per camera or LiDAR filter update with the thread
// CPU time of every stage and the feature counts (docs/evaluation.md, "Runtime: STATS.csv").
#include <fstream>
#include <map>
#include <string>

#include "licd/core/estimator/estimator.hpp"

namespace licd::replay {

class StatsWriter {
 public:
  explicit StatsWriter(const std::string& path);  // throws if the file cannot be written

  // The KLT front end's CPU time for the frame at t_cam, paired with its update later (a frame
  // is updated in whichever feed call releases it).
  void frame_tracked(double t_cam, double tracking_ms);
  void write(const estimator::FeedResult& r);

 private:
  std::ofstream out_;
  std::map<double, double> tracking_ms_;  // t_cam -> ms, frames not updated yet
  double pending_propagation_ms_ = 0.0;   // IMU-only propagation since the last row
};

}  // namespace licd::replay
