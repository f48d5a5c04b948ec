#include "licd/core/estimator/ekf_update.hpp"

#include <algorithm>

#include <boost/math/distributions/chi_squared.hpp>
#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "licd/core/so3.hpp"

namespace licd::estimator {

bool nullspace_project(const Eigen::MatrixXd& H_f, Eigen::MatrixXd& H_x, Eigen::VectorXd& r) {
  const Eigen::Index m = H_f.rows(), k = H_f.cols();
  if (m <= k) return false;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(H_f);
  // Q^T applied as a product of reflectors: O(m k n), Q is never formed.
  H_x.applyOnTheLeft(qr.householderQ().adjoint());
  r.applyOnTheLeft(qr.householderQ().adjoint());
  H_x = H_x.bottomRows(m - k).eval();
  r = r.tail(m - k).eval();
  return true;
}

void compress(Eigen::MatrixXd& H, Eigen::VectorXd& r) {
  const Eigen::Index m = H.rows(), n = H.cols();
  if (m <= n) return;
  // Tall systems: the Cholesky factor of H^T H is the R of H's QR (up to row signs), at a
  // quarter of the cost; r' = R^-T H^T r. Householder QR when H^T H is ill-conditioned.
  if (m > 4 * n) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    A.selfadjointView<Eigen::Lower>().rankUpdate(H.transpose());
    const Eigen::LLT<Eigen::MatrixXd> llt(A);
    if (llt.info() == Eigen::Success) {
      const Eigen::VectorXd d = llt.matrixL().toDenseMatrix().diagonal();
      if (d.minCoeff() > 1e-6 * d.maxCoeff()) {
        Eigen::VectorXd b = H.transpose() * r;
        llt.matrixL().solveInPlace(b);
        H = llt.matrixU();
        r = std::move(b);
        return;
      }
    }
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(H);
  r.applyOnTheLeft(qr.householderQ().adjoint());
  H = qr.matrixQR().topRows(n).triangularView<Eigen::Upper>();
  r = r.head(n).eval();
}

double chi2_quantile_95(int dof) {
  const boost::math::chi_squared_distribution<double> dist(static_cast<double>(dof < 1 ? 1 : dof));
  return boost::math::quantile(dist, 0.95);
}

namespace {
Eigen::MatrixXd innovation_covariance(const State& state, const LinearizedMeasurement& m) {
  const Eigen::MatrixXd P_sub = covariance_block(state, m.H.vars, m.H.vars);
  Eigen::MatrixXd S = m.H.H * P_sub * m.H.H.transpose();
  S.diagonal().array() += 1.0;
  return S;
}

bool is_tall(const LinearizedMeasurement& m) { return m.H.H.rows() > m.H.H.cols(); }

// A tall measurement as its n compressed rows; `unexplained` gets |r|^2 minus what they keep,
// the residual outside H's range (with H = Q1 R1, r1 = Q1^T r: |r|^2 - |r1|^2).
LinearizedMeasurement compressed(const LinearizedMeasurement& m, double* unexplained = nullptr) {
  LinearizedMeasurement c = m;
  compress(c.H.H, c.r);
  if (unexplained != nullptr) *unexplained = std::max(0.0, m.r.squaredNorm() - c.r.squaredNorm());
  return c;
}
}  // namespace

double mahalanobis_squared(const State& state, const LinearizedMeasurement& m) {
  // Tall: Q^T S Q = blockdiag(R1 P R1^T + I, I), so the same value costs an n x n solve
  // instead of a rows x rows one (a SLAM plane is inserted from hundreds of points).
  if (is_tall(m)) {
    double unexplained = 0.0;
    const LinearizedMeasurement c = compressed(m, &unexplained);
    return mahalanobis_squared(state, c) + unexplained;
  }
  const Eigen::MatrixXd S = innovation_covariance(state, m);
  return m.r.dot(S.ldlt().solve(m.r));
}

bool passes_chi2(const State& state, const LinearizedMeasurement& m, double multiplier) {
  if (m.rows() == 0) return false;
  const double d2 = mahalanobis_squared(state, m);
  return std::isfinite(d2) && d2 < multiplier * chi2_quantile_95(m.rows());
}

LinearizedMeasurement stack(const std::vector<LinearizedMeasurement>& parts) {
  int rows = 0;
  for (const auto& p : parts) rows += p.rows();
  JacobianBuilder builder(rows);
  LinearizedMeasurement out;
  out.r.resize(rows);
  int row = 0;
  for (const auto& p : parts) {
    out.r.segment(row, p.rows()) = p.r;
    int col = 0;
    for (const VarBlock& v : p.H.vars) {
      builder.add(v, row, p.H.H.block(0, col, p.rows(), v.size));
      col += v.size;
    }
    row += p.rows();
  }
  out.H = builder.build();
  return out;
}

void ekf_update(State& state, const LinearizedMeasurement& m) {
  if (m.rows() == 0) return;
  if (is_tall(m)) return ekf_update(state, compressed(m));  // the same information, n rows
  const Eigen::MatrixXd PHt = covariance_columns(state, m.H.vars) * m.H.H.transpose();  // N x m
  const Eigen::MatrixXd S = innovation_covariance(state, m);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  const Eigen::MatrixXd Kt = ldlt.solve(PHt.transpose());  // m x N, K = PHt S^-1
  const Eigen::VectorXd dx = Kt.transpose() * m.r;
  state.P.noalias() -= PHt * Kt;  // P - K S K^T == P - PHt S^-1 PHt^T
  enforce_symmetry(state);
  apply_correction(state, dx);
}

void iterated_ekf_update(State& state, const State& prior, const LinearizedMeasurement& m) {
  const Eigen::VectorXd diff = state_difference(state, prior);
  LinearizedMeasurement shifted = m;
  int col = 0;
  for (const VarBlock& v : m.H.vars) {
    shifted.r += m.H.H.middleCols(col, v.size) * diff.segment(v.index, v.size);
    col += v.size;
  }
  state = prior;
  ekf_update(state, shifted);
}

Eigen::VectorXd state_difference(const State& a, const State& b) {
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(b.dimension());
  const auto rotation = [](const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
    return so3::log(R_b.transpose() * R_a);  // right perturbation: R_a = R_b exp(dtheta)
  };
  dx.segment<3>(kImuTheta) = rotation(a.imu.R_ItoG, b.imu.R_ItoG);
  dx.segment<3>(kImuBg) = a.imu.b_g - b.imu.b_g;
  dx.segment<3>(kImuVel) = a.imu.v_IinG - b.imu.v_IinG;
  dx.segment<3>(kImuBa) = a.imu.b_a - b.imu.b_a;
  dx.segment<3>(kImuPos) = a.imu.p_IinG - b.imu.p_IinG;
  const SensorCalibration* calib_a[] = {&a.camera_calib, &a.lidar_calib};
  const SensorCalibration* calib_b[] = {&b.camera_calib, &b.lidar_calib};
  for (int k = 0; k < 2; ++k) {
    const SensorCalibration& ca = *calib_a[k];
    const SensorCalibration& cb = *calib_b[k];
    if (cb.rotation.active()) dx.segment<3>(cb.rotation.index) = rotation(ca.R_StoI, cb.R_StoI);
    if (cb.translation.active()) dx.segment<3>(cb.translation.index) = ca.p_IinS - cb.p_IinS;
    if (cb.time_offset.active()) dx(cb.time_offset.index) = ca.dt_StoI - cb.dt_StoI;
  }
  const CloneMap* clones_a[] = {&a.camera_clones, &a.lidar_clones};
  const CloneMap* clones_b[] = {&b.camera_clones, &b.lidar_clones};
  for (int k = 0; k < 2; ++k) {
    for (const auto& [t, cb] : *clones_b[k]) {
      const Clone& ca = clones_a[k]->at(t);
      dx.segment<3>(cb.var.index) = rotation(ca.pose.R_ItoG, cb.pose.R_ItoG);
      dx.segment<3>(cb.var.index + 3) = ca.pose.p_IinG - cb.pose.p_IinG;
    }
  }
  for (const auto& [id, p] : b.slam_points) dx.segment<3>(p.var.index) = a.slam_points.at(id).p_FinG - p.p_FinG;
  for (const auto& [id, p] : b.slam_planes) dx.segment<3>(p.var.index) = a.slam_planes.at(id).pi_inA - p.pi_inA;
  return dx;
}

CorrectionSize correction_size(const State& state, const Eigen::VectorXd& dx) {
  CorrectionSize out;
  const auto add = [&](Eigen::Index rotation_index, Eigen::Index position_index) {
    out.rotation_rad = std::max(out.rotation_rad, dx.segment<3>(rotation_index).norm());
    out.position_m = std::max(out.position_m, dx.segment<3>(position_index).norm());
  };
  add(kImuTheta, kImuPos);
  for (const CloneMap* clones : {&state.camera_clones, &state.lidar_clones}) {
    for (const auto& [t, c] : *clones) add(c.var.index, c.var.index + 3);
  }
  return out;
}

namespace {
void correct_rotation(Eigen::Matrix3d& R, const Eigen::Vector3d& dtheta) {
  R = so3::orthonormalize(R * so3::exp(dtheta));
}
}  // namespace

void apply_correction(State& state, const Eigen::VectorXd& dx) {
  ImuState& x = state.imu;
  correct_rotation(x.R_ItoG, dx.segment<3>(kImuTheta));
  x.b_g += dx.segment<3>(kImuBg);
  x.v_IinG += dx.segment<3>(kImuVel);
  x.b_a += dx.segment<3>(kImuBa);
  x.p_IinG += dx.segment<3>(kImuPos);
  for (SensorCalibration* c : {&state.camera_calib, &state.lidar_calib}) {
    if (c->rotation.active()) correct_rotation(c->R_StoI, dx.segment<3>(c->rotation.index));
    if (c->translation.active()) c->p_IinS += dx.segment<3>(c->translation.index);
    if (c->time_offset.active()) c->dt_StoI += dx(c->time_offset.index);
  }
  for (CloneMap* clones : {&state.camera_clones, &state.lidar_clones}) {
    for (auto& [t, clone] : *clones) {
      correct_rotation(clone.pose.R_ItoG, dx.segment<3>(clone.var.index));
      clone.pose.p_IinG += dx.segment<3>(clone.var.index + 3);
    }
  }
  for (auto& [id, p] : state.slam_points) p.p_FinG += dx.segment<3>(p.var.index);
  for (auto& [id, p] : state.slam_planes) p.pi_inA += dx.segment<3>(p.var.index);
}

}  // namespace licd::estimator
