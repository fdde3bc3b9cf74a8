#pragma once
// Poses and informations the pose-graph tests build their cases from.
#include <Eigen/Geometry>

#include "lvio/relative_pose_factor.hpp"

namespace lvio::test {

using Matrix12d = Eigen::Matrix<double, 12, 12>;

inline Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  return a < 1e-15 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}
inline Eigen::Isometry3d make_pose(const Eigen::Vector3d& rotation_vector, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = exp_so3(rotation_vector);
  T.translation() = t;
  return T;
}
// Λ of independent noise: σ_t (m) on each position axis, σ_r (rad) on each rotation axis.
inline Matrix6d diagonal_information(double sigma_t, double sigma_r) {
  const Matrix6d L = RelativePoseFactor::diagonal_sqrt_information(sigma_t, sigma_r);
  return L.transpose() * L;
}

}  // namespace lvio::test
