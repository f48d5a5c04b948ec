#pragma once
// A deterministic, non-trivial pose record for the output tests.
#include <cmath>

#include "licd/daemon/pose_record.hpp"

namespace licd::daemon::test {

inline PoseRecord sample_pose(std::uint32_t sequence = 42) {
  PoseRecord r;
  r.sequence = sequence;
  r.monotonic_ns = 123'456'789'012LL + sequence * 2'500'000LL;
  r.utc_ns = 1'765'000'000'000'000'000LL + sequence * 2'500'000LL;
  r.p_IinG = {12.5, -3.25, 1.75};
  const Eigen::Quaterniond q = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX());
  set_q_ItoG(r, q);
  r.v_IinG = {4.0, -0.5, 0.25};
  r.w_inI = {0.01, -0.02, 0.3};
  // A symmetric positive-definite covariance with distinct entries.
  Eigen::Matrix<double, 6, 6> a;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) a(i, j) = 0.01 * std::sin(1.0 + i * 6 + j);
  pose_covariance(r) = a * a.transpose() + 1e-4 * Eigen::Matrix<double, 6, 6>::Identity();
  r.cov_v_IinG = {0.04, 0.001, 0, 0.001, 0.09, 0, 0, 0, 0.16};
  r.status = TrackingStatus::kTracking;
  r.cause = HealthCause::kNone;
  r.sensors = kSensorImu | kSensorLidar;
  r.reset_counter = 3;
  return r;
}

}  // namespace licd::daemon::test
