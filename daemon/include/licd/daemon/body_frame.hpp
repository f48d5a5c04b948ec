#pragma once
// The vehicle body frame B that outputs report (config `output_frame:`): T_ItoB, a rotation and
// a lever arm, p_inB = R_ItoB p_inI + p_IinB. The estimator's pose is the IMU's (I in G); the
// autopilot wants its own body's, and the IMU is rarely mounted at it or aligned with it.
//
// With R_BtoG = R_ItoG R_BtoI and p_BinI = -R_ItoB^T p_IinB (B's origin in I):
//   p_BinG = p_IinG + R_ItoG p_BinI
//   v_BinG = v_IinG + R_ItoG (w_inI x p_BinI)          (the lever arm's velocity)
//   w_inB  = R_ItoB w_inI
// The pose covariance keeps the conventions' error definitions, now of B: the right
// perturbation R_BtoG = R_hat Exp(dtheta_B) gives dtheta_B = R_ItoB dtheta_I, and
// dp_B = dp_I - R_ItoG [p_BinI]x dtheta_I (the lever arm turns orientation error into
// position error). v stays in G: its covariance is kept (the lever-arm term's share neglected).
#include "licd/daemon/pose_record.hpp"

namespace licd::daemon {

struct BodyFrame {
  Eigen::Quaterniond q_ItoB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_IinB = Eigen::Vector3d::Zero();  // m
  bool identity() const { return q_ItoB.angularDistance(Eigen::Quaterniond::Identity()) == 0 && p_IinB.isZero(0); }
};

// The record of the IMU pose re-expressed for B: p_IinG, q_ItoG, v_IinG, w_inI and the
// covariances of the returned record are those of B (the field names keep I: the record type
// is shared). Health, time and sequence are copied.
PoseRecord to_body_frame(const PoseRecord& imu_pose, const BodyFrame& body);

}  // namespace licd::daemon
