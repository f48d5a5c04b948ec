#pragma once
// The tools' names for the TUM trajectory format, which lives in drivers/recording
// (licd/drivers/recording/trajectory_io.hpp) so that the daemon needs nothing of tools/.
#include "licd/drivers/recording/trajectory_io.hpp"

namespace licd::tools {

using recording::parse_tum;
using recording::read_tum;
using recording::StampedPose;
using recording::TrajectoryReadResult;
using recording::write_tum;
using recording::write_tum_line;

}  // namespace licd::tools
