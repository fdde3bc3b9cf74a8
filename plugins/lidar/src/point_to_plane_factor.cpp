#include "point_to_plane_factor.hpp"

#include <Eigen/Geometry>

#include "lvio/so3.hpp"

namespace lvio::lidar {

PointToPlaneFactor::PointToPlaneFactor(const Eigen::Vector3d& point_in_scan, const Plane& plane_in_map,
                                       double sigma_m)
    : point_(point_in_scan), plane_(plane_in_map), inv_sigma_(1.0 / sigma_m) {}

bool PointToPlaneFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Map<const Eigen::Quaterniond> q_s(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> p_s(parameters[1]);
  const Eigen::Map<const Eigen::Quaterniond> q_m(parameters[2]);
  const Eigen::Map<const Eigen::Vector3d> p_m(parameters[3]);

  const Eigen::Matrix3d R_m = q_m.toRotationMatrix();
  const Eigen::Vector3d RP = q_s.toRotationMatrix() * point_;
  const Eigen::Vector3d d_w = RP + p_s - p_m;  // the point relative to the map keyframe, in the world frame
  residuals[0] = plane_.distance(R_m.transpose() * d_w) * inv_sigma_;
  if (!jacobians) return true;

  // d r / d world point: the plane normal rotated into the world.
  const Eigen::Matrix<double, 1, 3> J_w = (R_m * plane_.normal).transpose() * inv_sigma_;
  using Map13 = Eigen::Map<Eigen::Matrix<double, 1, 3>>;
  using Map14 = Eigen::Map<Eigen::Matrix<double, 1, 4>>;
  if (jacobians[0]) Map14{jacobians[0]} = rotation_jacobian_to_ambient<1>(-J_w * skew(RP), parameters[0]);
  if (jacobians[1]) Map13{jacobians[1]} = J_w;
  if (jacobians[2]) Map14{jacobians[2]} = rotation_jacobian_to_ambient<1>(J_w * skew(d_w), parameters[2]);
  if (jacobians[3]) Map13{jacobians[3]} = -J_w;
  return true;
}

}  // namespace lvio::lidar
