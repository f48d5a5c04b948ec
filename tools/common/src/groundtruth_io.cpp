#include "licd/tools/groundtruth_io.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace licd::tools {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// The comma-separated fields of a row; false on a field that is not a number.
bool split_numbers(std::string_view line, std::int64_t& stamp_ns, std::vector<double>& values) {
  values.clear();
  bool first = true;
  while (true) {
    const std::size_t comma = line.find(',');
    const std::string_view field = trim(line.substr(0, comma));
    const char* end = field.data() + field.size();
    const auto r = first ? std::from_chars(field.data(), end, stamp_ns)
                         : std::from_chars(field.data(), end, values.emplace_back());
    if (field.empty() || r.ec != std::errc() || r.ptr != end) return false;
    first = false;
    if (comma == std::string_view::npos) return true;
    line.remove_prefix(comma + 1);
  }
}

bool is_data_line(std::string_view line) {
  line = trim(line);
  return !line.empty() && line.front() != '#';
}

}  // namespace

TrajectoryReadResult parse_euroc_groundtruth(std::istream& in) {
  TrajectoryReadResult result;
  std::string raw;
  std::size_t line_number = 0;
  std::vector<double> v;
  auto reject = [&](const std::string& why) {
    if (result.lines_rejected++ == 0) result.first_error = "line " + std::to_string(line_number) + ": " + why;
  };
  while (std::getline(in, raw)) {
    ++line_number;
    if (!is_data_line(raw)) continue;
    std::int64_t stamp_ns = 0;
    if (!split_numbers(trim(raw), stamp_ns, v) || v.size() < 7 || stamp_ns < 0) {
      reject("expected 'timestamp [ns], p x y z, q w x y z[, ...]'");
      continue;
    }
    bool finite = true;
    for (std::size_t i = 0; i < 7; ++i) finite = finite && std::isfinite(v[i]);
    if (!finite) {
      reject("non-finite value");
      continue;
    }
    StampedPose pose;
    pose.t = static_cast<double>(stamp_ns) * 1e-9;
    pose.p_IinG = {v[0], v[1], v[2]};
    pose.q_ItoG = Eigen::Quaterniond(v[3], v[4], v[5], v[6]);  // w x y z
    if (pose.q_ItoG.norm() < 1e-9) {
      reject("zero quaternion");
      continue;
    }
    pose.q_ItoG.normalize();
    result.poses.push_back(pose);
  }
  return result;
}

TrajectoryReadResult read_trajectory_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open trajectory file " + path.string());
  std::stringstream text;
  text << in.rdbuf();
  const std::string content = text.str();
  std::istringstream lines(content);
  bool euroc = false;
  for (std::string line; std::getline(lines, line);) {
    if (!is_data_line(line)) continue;
    euroc = line.find(',') != std::string::npos;
    break;
  }
  std::istringstream again(content);
  return euroc ? parse_euroc_groundtruth(again) : parse_tum(again);
}

}  // namespace licd::tools
