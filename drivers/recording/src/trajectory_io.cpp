#include "licd/drivers/recording/trajectory_io.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace licd::recording {

TrajectoryReadResult parse_tum(std::istream& in) {
  TrajectoryReadResult result;
  std::string line;
  std::size_t line_number = 0;
  auto reject = [&](const std::string& why) {
    if (result.lines_rejected++ == 0) {
      result.first_error = "line " + std::to_string(line_number) + ": " + why;
    }
  };
  while (std::getline(in, line)) {
    ++line_number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    double v[8];
    int n = 0;
    while (n < 8 && fields >> v[n]) ++n;
    std::string extra;
    if (n != 8 || (fields >> extra)) {
      reject("expected 8 numbers 't x y z qx qy qz qw'");
      continue;
    }
    bool finite = true;
    for (double x : v) finite = finite && std::isfinite(x);
    if (!finite) {
      reject("non-finite value");
      continue;
    }
    StampedPose pose;
    pose.t = v[0];
    pose.p_IinG = {v[1], v[2], v[3]};
    pose.q_ItoG = Eigen::Quaterniond(v[7], v[4], v[5], v[6]);
    if (pose.q_ItoG.norm() < 1e-9) {
      reject("zero quaternion");
      continue;
    }
    pose.q_ItoG.normalize();
    result.poses.push_back(pose);
  }
  return result;
}

TrajectoryReadResult read_tum(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open trajectory file " + path.string());
  return parse_tum(in);
}

void write_tum_line(std::ostream& out, const StampedPose& pose) {
  const Eigen::Quaterniond& q = pose.q_ItoG;
  out << std::fixed << std::setprecision(9) << pose.t << std::setprecision(9) << ' '
      << pose.p_IinG.x() << ' ' << pose.p_IinG.y() << ' ' << pose.p_IinG.z() << ' ' << q.x() << ' '
      << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
}

void write_tum(const std::filesystem::path& path, const std::vector<StampedPose>& poses) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write trajectory file " + path.string());
  out << "# t x y z qx qy qz qw  (p_IinG, q_ItoG Hamilton)\n";
  for (const auto& pose : poses) write_tum_line(out, pose);
}

}  // namespace licd::recording
