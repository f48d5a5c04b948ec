#pragma once
// Ground-truth trajectories as datasets ship them, next to licd's TUM files:
//   EuRoC state_groundtruth_estimate0/data.csv:
//     "#timestamp [ns], p_RS_R_x [m], p_RS_R_y, p_RS_R_z, q_RS_w [], q_RS_x, q_RS_y, q_RS_z, ..."
//     (the body frame R_S in the Vicon frame R; velocity and bias columns, when present, are
//     ignored), comma-separated, stamps in nanoseconds.
//   TUM: "t x y z qx qy qz qw", seconds (trajectory_io.hpp).
#include <filesystem>
#include <iosfwd>

#include "licd/tools/trajectory_io.hpp"

namespace licd::tools {

// Parses EuRoC ground-truth CSV into poses (t in seconds, q normalized). Rows that are not at
// least 8 finite numbers, or whose quaternion is zero, are rejected and counted.
TrajectoryReadResult parse_euroc_groundtruth(std::istream& in);

// A TUM or EuRoC CSV trajectory, told apart by its first data line (commas: EuRoC).
// Throws std::runtime_error when the file cannot be opened.
TrajectoryReadResult read_trajectory_file(const std::filesystem::path& path);

}  // namespace licd::tools
