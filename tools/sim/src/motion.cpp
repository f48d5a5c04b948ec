#include "licd/sim/motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "licd/core/so3.hpp"

namespace licd::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d rot_z(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Pose of the recorded trajectory at its own time s (linear position, geodesic rotation).
ControlPose interpolate(const std::vector<tools::StampedPose>& poses, double s) {
  if (s <= poses.front().t) return {poses.front().q_ItoG.toRotationMatrix(), poses.front().p_IinG};
  if (s >= poses.back().t) return {poses.back().q_ItoG.toRotationMatrix(), poses.back().p_IinG};
  const auto it = std::upper_bound(poses.begin(), poses.end(), s,
                                   [](double v, const tools::StampedPose& p) { return v < p.t; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double f = (s - a.t) / (b.t - a.t);
  return {so3::interpolate(a.q_ItoG.toRotationMatrix(), b.q_ItoG.toRotationMatrix(), f),
          (1.0 - f) * a.p_IinG + f * b.p_IinG};
}

// Time warp from motion time x (since the end of the standstill) to trajectory time: the
// speed factor rises as a smoothstep over `ease` seconds, so velocity and acceleration start
// from zero; the same at the end of the file.
double ease_in(double x, double ease) {
  if (ease <= 0.0) return std::max(x, 0.0);
  if (x <= 0.0) return 0.0;
  if (x >= ease) return x - 0.5 * ease;
  const double r = x / ease;
  return ease * (r * r * r - 0.5 * r * r * r * r);
}

double warp(double x, double length, double ease) {
  const double motion_time = length + ease;  // ease-in and ease-out each lose ease/2
  if (x >= motion_time) return length;
  if (x > motion_time - ease) return length - ease_in(motion_time - x, ease);
  return ease_in(x, ease);
}

// Samples a closed-form path at 100 Hz: position and yaw-pitch-roll (z-y-x) as functions of s.
template <typename PathFn>
std::vector<tools::StampedPose> sample_path(double length_s, PathFn path_at) {
  std::vector<tools::StampedPose> poses;
  const double rate = 100.0;
  const auto n = static_cast<std::size_t>(std::ceil(std::max(length_s, 1.0) * rate)) + 1;
  poses.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double s = static_cast<double>(k) / rate;
    Eigen::Vector3d ypr;
    tools::StampedPose pose;
    pose.t = s;
    path_at(s, pose.p_IinG, ypr);
    const Eigen::Matrix3d R = rot_z(ypr[0]) *
                              Eigen::AngleAxisd(ypr[1], Eigen::Vector3d::UnitY()).toRotationMatrix() *
                              Eigen::AngleAxisd(ypr[2], Eigen::Vector3d::UnitX()).toRotationMatrix();
    pose.q_ItoG = Eigen::Quaterniond(R);
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace

std::vector<tools::StampedPose> default_path(double length_s) {
  return sample_path(length_s, [](double s, Eigen::Vector3d& p, Eigen::Vector3d& ypr) {
    p = {2.4 * std::sin(2 * kPi * s / 19.0), 1.6 * std::sin(2 * kPi * s / 13.0 + 0.5),
         1.3 + 0.35 * std::sin(2 * kPi * s / 8.0)};
    ypr = {2 * kPi * s / 37.0 + 0.7 * std::sin(2 * kPi * s / 11.0), 0.12 * std::sin(2 * kPi * s / 7.0 + 1.0),
           0.15 * std::sin(2 * kPi * s / 5.5)};
  });
}

std::vector<tools::StampedPose> corridor_path(double length_s) {
  return sample_path(length_s, [](double s, Eigen::Vector3d& p, Eigen::Vector3d& ypr) {
    p = {1.0 * s + 0.15 * std::sin(2 * kPi * s / 6.0), 0.25 * std::sin(2 * kPi * s / 9.0),
         1.3 + 0.04 * std::sin(2 * kPi * s / 0.9)};
    ypr = {0.3 * std::sin(2 * kPi * s / 7.0), 0.06 * std::sin(2 * kPi * s / 3.1), 0.05 * std::sin(2 * kPi * s / 1.8)};
  });
}

Eigen::Matrix3d mount_rotation(const std::vector<tools::StampedPose>& poses) {
  // Up: the body axis nearest to the mean world-up direction seen in the body.
  Eigen::Vector3d up_inI = Eigen::Vector3d::Zero();
  for (const auto& pose : poses) up_inI += pose.q_ItoG.toRotationMatrix().transpose() * Eigen::Vector3d::UnitZ();
  int up = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(up_inI[i]) > std::abs(up_inI[up])) up = i;
  }
  const Eigen::Vector3d z_M = Eigen::Vector3d::Unit(up) * (up_inI[up] < 0.0 ? -1.0 : 1.0);
  // Forward: of the four horizontal body directions, the one the body moves towards most
  // (sum of positive velocity projections); ties keep the first in the order +a, +b, -a, -b.
  const int a = (up + 1) % 3;
  const int b = (up + 2) % 3;
  const Eigen::Vector3d candidates[4] = {Eigen::Vector3d::Unit(a), Eigen::Vector3d::Unit(b), -Eigen::Vector3d::Unit(a),
                                         -Eigen::Vector3d::Unit(b)};
  double score[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k + 1 < poses.size(); ++k) {
    const Eigen::Vector3d d_inI =
        poses[k].q_ItoG.toRotationMatrix().transpose() * (poses[k + 1].p_IinG - poses[k].p_IinG);
    for (int c = 0; c < 4; ++c) score[c] += std::max(0.0, d_inI.dot(candidates[c]));
  }
  int best = 0;
  for (int c = 1; c < 4; ++c) {
    if (score[c] > 1.05 * score[best]) best = c;  // a clear preference only
  }
  Eigen::Matrix3d R_MtoI;
  R_MtoI.col(0) = candidates[best];
  R_MtoI.col(1) = z_M.cross(candidates[best]);
  R_MtoI.col(2) = z_M;
  return R_MtoI;
}

std::vector<tools::StampedPose> yaw_only(const std::vector<tools::StampedPose>& poses) {
  const Eigen::Matrix3d R_MtoI = mount_rotation(poses);
  std::vector<tools::StampedPose> out = poses;
  for (auto& pose : out) {
    const Eigen::Matrix3d R_MtoG = pose.q_ItoG.toRotationMatrix() * R_MtoI;
    pose.q_ItoG = Eigen::Quaterniond(rot_z(std::atan2(R_MtoG(1, 0), R_MtoG(0, 0))));
  }
  return out;
}

Motion build_motion(std::vector<tools::StampedPose> poses, const MotionOptions& options) {
  if (poses.size() < 2) throw std::invalid_argument("trajectory: needs at least two poses");
  for (std::size_t k = 1; k < poses.size(); ++k) {
    if (!(poses[k].t > poses[k - 1].t)) {
      throw std::invalid_argument("trajectory: times must increase (pose " + std::to_string(k) + ")");
    }
  }
  if (options.yaw_only) poses = yaw_only(poses);
  const double length = poses.back().t - poses.front().t;
  const double standstill = std::max(options.standstill_s, 0.0);
  const double ease = std::min(std::max(options.ease_s, 0.0), 0.5 * length);
  const double duration =
      options.duration_s > 0.0 ? options.duration_s : standstill + length + ease;
  const double dt = options.knot_spacing_s;
  if (!(dt > 0.0)) throw std::invalid_argument("trajectory: knot spacing must be positive");

  // Control pose k at time (k - 1) * dt, so that the spline starts at t = 0.
  const auto n = static_cast<std::size_t>(std::ceil(duration / dt)) + 3;
  std::vector<ControlPose> controls;
  controls.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = (static_cast<double>(k) - 1.0) * dt;
    controls.push_back(interpolate(poses, poses.front().t + warp(t - standstill, length, ease)));
  }
  return {SplineSE3(-dt, dt, std::move(controls)), duration};
}

}  // namespace licd::sim
