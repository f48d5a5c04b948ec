#include "stats_writer.hpp"

#include <iomanip>
#include <stdexcept>

namespace licd::replay {

namespace {

constexpr const char* kHeader =
    "t,sensor,propagation_ms,deskew_ms,extraction_ms,plane_tracking_ms,msckf_plane_ms,"
    "slam_plane_ms,visual_tracking_ms,msckf_point_ms,slam_point_ms,marginalization_ms,total_ms,"
    "planar_points,tracked_points,msckf_planes,slam_planes,msckf_points,slam_points";

struct Row {
  double t = 0.0;
  const char* sensor = "";
  double propagation = 0, deskew = 0, extraction = 0, plane_tracking = 0, msckf_plane = 0, slam_plane = 0;
  double visual_tracking = 0, msckf_point = 0, slam_point = 0, marginalization = 0;
  int planar_points = 0, tracked_points = 0, msckf_planes = 0, slam_planes = 0, msckf_points = 0, slam_points = 0;

  double total() const {
    return propagation + deskew + extraction + plane_tracking + msckf_plane + slam_plane + visual_tracking +
           msckf_point + slam_point + marginalization;
  }
};

void write_row(std::ofstream& out, const Row& r) {
  out << std::setprecision(17) << r.t << ',' << r.sensor << std::setprecision(6);
  for (double ms : {r.propagation, r.deskew, r.extraction, r.plane_tracking, r.msckf_plane, r.slam_plane,
                    r.visual_tracking, r.msckf_point, r.slam_point, r.marginalization, r.total()}) {
    out << ',' << ms;
  }
  for (int n : {r.planar_points, r.tracked_points, r.msckf_planes, r.slam_planes, r.msckf_points, r.slam_points}) {
    out << ',' << n;
  }
  out << '\n';
}

}  // namespace

StatsWriter::StatsWriter(const std::string& path) : out_(path) {
  if (!out_) throw std::runtime_error("cannot write " + path);
  out_ << kHeader << '\n';
}

void StatsWriter::frame_tracked(double t_cam, double tracking_ms) { tracking_ms_[t_cam] = tracking_ms; }

void StatsWriter::write(const estimator::FeedResult& r) {
  pending_propagation_ms_ += r.imu_propagation_ms;
  for (const estimator::VisualUpdateStats& v : r.visual) {
    Row row;
    row.t = v.t_cam;
    row.sensor = "cam0";
    row.propagation = v.propagation_ms + pending_propagation_ms_;
    if (const auto it = tracking_ms_.find(v.t_cam); it != tracking_ms_.end()) row.visual_tracking = it->second;
    tracking_ms_.erase(tracking_ms_.begin(), tracking_ms_.upper_bound(v.t_cam));  // dropped frames too
    row.msckf_point = v.msckf_ms;
    row.slam_point = v.slam_ms;
    row.marginalization = v.marginalization_ms;
    row.msckf_points = v.msckf.used;
    row.slam_points = v.slam.used;
    write_row(out_, row);
    pending_propagation_ms_ = 0.0;
  }
  for (const lidar::LidarUpdateStats& l : r.lidar) {
    Row row;
    row.t = l.t_sensor;
    row.sensor = "lidar0";
    row.propagation = l.propagation_ms + pending_propagation_ms_;
    row.deskew = l.deskew_ms;
    row.extraction = l.extraction_ms;
    row.plane_tracking = l.tracking_ms;
    row.msckf_plane = l.msckf_update_ms;
    row.slam_plane = l.slam_update_ms;
    row.marginalization = l.marginalization_ms;
    row.planar_points = l.planar_points;
    row.tracked_points = l.tracked_points;
    row.msckf_planes = l.msckf_planes;
    row.slam_planes = l.slam_planes_used;
    write_row(out_, row);
    pending_propagation_ms_ = 0.0;
  }
}

}  // namespace licd::replay
