#pragma once
// Filter state of LIC-Fusion 2.0, Eq. (1): IMU state, camera-IMU and LiDAR-IMU calibration,
// camera and LiDAR clones, SLAM points (global) and SLAM planes (anchored closest point),
// plus the error-state covariance. Values and covariance bookkeeping only; the operations on
// the covariance live in covariance_ops.hpp, propagation and updates elsewhere.
//
// Error state (conventions.hpp): right perturbation on R_ItoG, R_CtoI, R_LtoI; additive on
// everything else. IMU error order (15): [dtheta, db_g, dv_IinG, db_a, dp_IinG] (the paper's
// order of x_I). A clone's error (6): [dtheta, dp_IinG].
#include <cstdint>
#include <functional>
#include <map>

#include <Eigen/Core>

namespace licd::estimator {

// Location of one variable in the error-state covariance. index < 0: not estimated (fixed),
// e.g. a calibration whose online estimation is switched off.
struct VarBlock {
  int index = -1;
  int size = 0;
  bool active() const { return index >= 0; }
};

struct ImuState {
  Eigen::Matrix3d R_ItoG = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_IinG = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_IinG = Eigen::Vector3d::Zero();
};
inline constexpr int kImuErrorSize = 15;
inline constexpr int kImuTheta = 0, kImuBg = 3, kImuVel = 6, kImuBa = 9, kImuPos = 12;

// Rigid sensor-to-IMU calibration x_calib, Eq. (3)/(4): R_StoI (right error, in S),
// p_IinS (= paper's ^S p_I), time offset dt_StoI with t_imu = t_sensor + dt_StoI.
struct SensorCalibration {
  Eigen::Matrix3d R_StoI = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_IinS = Eigen::Vector3d::Zero();
  double dt_StoI = 0.0;  // s
  VarBlock rotation, translation, time_offset;

  Eigen::Matrix3d R_ItoS() const { return R_StoI.transpose(); }
  Eigen::Vector3d p_SinI() const { return -R_StoI * p_IinS; }
};

struct Pose {
  Eigen::Matrix3d R_ItoG = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_IinG = Eigen::Vector3d::Zero();
};

// A stochastic clone of the IMU pose at a sensor time (x_C, x_L of Eq. (1)).
struct Clone {
  Pose pose;      // current estimate
  Pose pose_fej;  // first estimate (the value at cloning), for FEJ Jacobians
  Eigen::Vector3d w_inI = Eigen::Vector3d::Zero();   // bias-corrected rate at cloning
  Eigen::Vector3d v_IinG = Eigen::Vector3d::Zero();  // velocity at cloning
  double t_imu = 0.0;  // IMU-clock time the pose was cloned at (t_sensor + dt_StoI then)
  VarBlock var;   // size 6: [dtheta, dp_IinG]
};

struct PointLandmark {
  Eigen::Vector3d p_FinG = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_FinG_fej = Eigen::Vector3d::Zero();
  int updates = 0;  // SLAM updates that used an observation of the point since its insertion
  // Its latest observation failed the chi-square gate: the track no longer follows one fixed
  // point (a slide, a T-junction at an occlusion edge), so the point is retired.
  bool failed_gate = false;
  VarBlock var;  // size 3
};

// Closest-point plane pi_inA = n_inA * d_inA in the LiDAR frame of the anchor clone.
struct PlaneLandmark {
  Eigen::Vector3d pi_inA = Eigen::Vector3d::Zero();
  double anchor_time = 0.0;  // key (sensor time) of the anchoring LiDAR clone
  VarBlock var;  // size 3
};

using CloneMap = std::map<double, Clone>;  // keyed by the sensor's time stamp, s
using PointMap = std::map<std::uint64_t, PointLandmark>;  // keyed by feature id
using PlaneMap = std::map<std::uint64_t, PlaneLandmark>;  // keyed by plane id

class State {
 public:
  State();

  double time = 0.0;  // IMU-clock time of the IMU state, s
  ImuState imu;
  ImuState imu_fej;   // linearization point of the next propagation (FEJ)
  VarBlock imu_var{0, kImuErrorSize};
  SensorCalibration camera_calib;
  SensorCalibration lidar_calib;
  CloneMap camera_clones;
  CloneMap lidar_clones;
  PointMap slam_points;
  PlaneMap slam_planes;

  Eigen::MatrixXd P;  // error-state covariance, dimension() x dimension()

  int dimension() const { return static_cast<int>(P.rows()); }
  // Visits every VarBlock of the state (active or not), for index bookkeeping.
  void for_each_var(const std::function<void(VarBlock&)>& visit);
  // IMU pose block (dtheta, dp) of the covariance, 6x6.
  Eigen::Matrix<double, 6, 6> imu_pose_covariance() const;
  bool is_finite() const;
};

}  // namespace licd::estimator
