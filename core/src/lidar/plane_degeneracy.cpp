#include "licd/core/lidar/plane_degeneracy.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <Eigen/Eigenvalues>

namespace licd::lidar {

std::vector<Eigen::Vector3d> unmeasured_translations(const std::vector<WeightedNormal>& normals_inG) {
  std::vector<Eigen::Vector3d> out;
  if (normals_inG.empty()) return out;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (const auto& [n, w] : normals_inG) M += w * n * n.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
  if (eig.info() != Eigen::Success) return out;
  const boost::math::chi_squared_distribution<double> chi2(static_cast<double>(normals_inG.size()));
  const double threshold = boost::math::quantile(chi2, 0.99);
  for (int k = 0; k < 2; ++k) {  // ascending; the largest is measured by some plane
    if (eig.eigenvalues()(k) < threshold) out.push_back(eig.eigenvectors().col(k));
  }
  return out;
}

void remove_unmeasured_translations(estimator::LinearizedMeasurement& m, const estimator::State& state,
                                    const std::vector<Eigen::Vector3d>& directions_inG) {
  if (directions_inG.empty()) return;
  Eigen::Matrix3d keep = Eigen::Matrix3d::Identity();
  for (const Eigen::Vector3d& a : directions_inG) keep -= a * a.transpose();
  int col = 0;
  for (const estimator::VarBlock& v : m.H.vars) {
    for (const auto& [t, clone] : state.lidar_clones) {
      if (clone.var.index != v.index) continue;
      m.H.H.middleCols<3>(col + 3) = m.H.H.middleCols<3>(col + 3) * keep;  // [dtheta, dp_IinG]
      break;
    }
    col += v.size;
  }
}

}  // namespace licd::lidar
