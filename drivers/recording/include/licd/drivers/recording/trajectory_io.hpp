#pragma once
// Trajectory files in TUM format: one pose per line, "t x y z qx qy qz qw",
// the IMU (body) pose in the world: p_IinG and q_ItoG (Hamilton), t in seconds.
// The format of lic-replay's and licd's --trajectory-out, lic-sim's groundtruth.txt and lic-eval.
// Lines starting with '#' and blank lines are ignored.
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace licd::recording {

struct StampedPose {
  double t = 0.0;  // s
  Eigen::Vector3d p_IinG = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_ItoG = Eigen::Quaterniond::Identity();
};

struct TrajectoryReadResult {
  std::vector<StampedPose> poses;
  std::size_t lines_rejected = 0;  // malformed lines, non-finite values, zero quaternions
  std::string first_error;         // "line N: reason" for the first rejected line
};

// Parses a TUM stream. Quaternions are normalized; lines that are not 8 finite numbers,
// or whose quaternion has zero norm, are rejected and counted, never half-parsed.
TrajectoryReadResult parse_tum(std::istream& in);
// Reads a TUM file; throws std::runtime_error when the file cannot be opened.
TrajectoryReadResult read_tum(const std::filesystem::path& path);

// Writes one TUM line with enough digits to round-trip doubles in time and sub-mm pose.
void write_tum_line(std::ostream& out, const StampedPose& pose);
void write_tum(const std::filesystem::path& path, const std::vector<StampedPose>& poses);

}  // namespace licd::recording
