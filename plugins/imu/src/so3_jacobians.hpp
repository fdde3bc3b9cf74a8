#pragma once
// SO(3) pieces the IMU factor's analytic Jacobians need beyond lvio/so3.hpp: Exp and the right/left Jacobians and
// their inverses (Forster et al., "On-Manifold Preintegration", eqs. 8 and 9). Small angles use series so the factor
// stays exact near identity, where it spends most of its life.
#include <Eigen/Geometry>
#include <cmath>

#include "lvio/so3.hpp"

namespace lvio::imu {

inline Eigen::Quaterniond exp_quat(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-10) return Eigen::Quaterniond(1, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, w / a));
}

// Exp(w + dw) ≈ Exp(w) Exp(J_r(w) dw).
inline Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& w) {
  const double a = w.norm();
  const Eigen::Matrix3d W = skew(w);
  if (a < 1e-5) return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 6.0;
  return Eigen::Matrix3d::Identity() - (1 - std::cos(a)) / (a * a) * W + (a - std::sin(a)) / (a * a * a) * W * W;
}

// Log(Exp(r) Exp(d)) ≈ r + J_r⁻¹(r) d.
inline Eigen::Matrix3d right_jacobian_inverse(const Eigen::Vector3d& r) {
  const double a = r.norm();
  const Eigen::Matrix3d R = skew(r);
  if (a < 1e-5) return Eigen::Matrix3d::Identity() + 0.5 * R + R * R / 12.0;
  return Eigen::Matrix3d::Identity() + 0.5 * R + (1 / (a * a) - (1 + std::cos(a)) / (2 * a * std::sin(a))) * R * R;
}

// Log(Exp(d) Exp(r)) ≈ r + J_l⁻¹(r) d, and J_l⁻¹(r) = J_r⁻¹(−r).
inline Eigen::Matrix3d left_jacobian_inverse(const Eigen::Vector3d& r) { return right_jacobian_inverse(-r); }

}  // namespace lvio::imu
