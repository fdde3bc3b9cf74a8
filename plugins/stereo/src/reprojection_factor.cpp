#include "reprojection_factor.hpp"

#include <cmath>

#include "lvio/so3.hpp"

namespace lvio::stereo {

bool project_residual(const Eigen::Vector3d& P, const PinholeK& k, const Eigen::Vector2d& measured,
                      double inv_sigma, double* residuals, Eigen::Matrix<double, 2, 3>* J) {
  // Behind or on the camera plane the projection is meaningless; Ceres treats false as an infeasible step.
  if (P.z() < 1e-6) return false;
  const double iz = 1.0 / P.z();
  residuals[0] = (k.fx * P.x() * iz + k.cx - measured.x()) * inv_sigma;
  residuals[1] = (k.fy * P.y() * iz + k.cy - measured.y()) * inv_sigma;
  if (J) {
    *J << k.fx * iz, 0, -k.fx * P.x() * iz * iz,  //
        0, k.fy * iz, -k.fy * P.y() * iz * iz;
    *J *= inv_sigma;
  }
  return true;
}

ReprojectionFactor::ReprojectionFactor(const Eigen::Vector3d& host_bearing, const Eigen::Vector2d& measured,
                                       const PinholeK& k, const Eigen::Isometry3d& T_body_host_cam,
                                       const Eigen::Isometry3d& T_body_target_cam, double sigma_px)
    : bearing_(host_bearing),
      measured_(measured),
      k_(k),
      R_bh_(T_body_host_cam.rotation()),
      R_bt_(T_body_target_cam.rotation()),
      t_bh_(T_body_host_cam.translation()),
      t_bt_(T_body_target_cam.translation()),
      inv_sigma_(1.0 / sigma_px) {}

bool ReprojectionFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Map<const Eigen::Quaterniond> q_h(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> p_h(parameters[1]);
  const Eigen::Map<const Eigen::Quaterniond> q_t(parameters[2]);
  const Eigen::Map<const Eigen::Vector3d> p_t(parameters[3]);
  const double rho = parameters[4][0];
  if (rho <= 1e-9) return false;

  const Eigen::Matrix3d R_h = q_h.toRotationMatrix(), R_t = q_t.toRotationMatrix();
  const Eigen::Vector3d P_ch = bearing_ / rho;
  const Eigen::Vector3d P_bh = R_bh_ * P_ch + t_bh_;
  const Eigen::Vector3d RP = R_h * P_bh;
  const Eigen::Vector3d d_w = RP + p_h - p_t;  // world point relative to the target body
  const Eigen::Vector3d P_bt = R_t.transpose() * d_w;
  const Eigen::Vector3d P_ct = R_bt_.transpose() * (P_bt - t_bt_);

  Eigen::Matrix<double, 2, 3> Jp;
  if (!project_residual(P_ct, k_, measured_, inv_sigma_, residuals, jacobians ? &Jp : nullptr)) return false;
  if (!jacobians) return true;

  const Eigen::Matrix<double, 2, 3> J_w = Jp * R_bt_.transpose() * R_t.transpose();  // d r / d world point
  using Map23 = Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>>;
  using Map24 = Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>>;
  if (jacobians[0]) Map24{jacobians[0]} = rotation_jacobian_to_ambient<2>(-J_w * skew(RP), parameters[0]);
  if (jacobians[1]) Map23{jacobians[1]} = J_w;
  if (jacobians[2]) Map24{jacobians[2]} = rotation_jacobian_to_ambient<2>(J_w * skew(d_w), parameters[2]);
  if (jacobians[3]) Map23{jacobians[3]} = -J_w;
  if (jacobians[4]) Eigen::Map<Eigen::Vector2d>{jacobians[4]} = J_w * R_h * R_bh_ * (-bearing_ / (rho * rho));
  return true;
}

HostStereoFactor::HostStereoFactor(const Eigen::Vector3d& host_bearing, const Eigen::Vector2d& measured,
                                   const PinholeK& k, const Eigen::Isometry3d& T_right_left, double sigma_px)
    : bearing_(host_bearing),
      measured_(measured),
      k_(k),
      R_rl_(T_right_left.rotation()),
      t_rl_(T_right_left.translation()),
      inv_sigma_(1.0 / sigma_px) {}

bool HostStereoFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double rho = parameters[0][0];
  if (rho <= 1e-9) return false;
  const Eigen::Vector3d P = R_rl_ * bearing_ / rho + t_rl_;
  Eigen::Matrix<double, 2, 3> Jp;
  if (!project_residual(P, k_, measured_, inv_sigma_, residuals, jacobians ? &Jp : nullptr)) return false;
  if (jacobians && jacobians[0])
    Eigen::Map<Eigen::Vector2d>{jacobians[0]} = Jp * R_rl_ * (-bearing_ / (rho * rho));
  return true;
}

double best_fit_inverse_depth(const HostStereoFactor& factor, double inverse_depth) {
  double rho = inverse_depth;
  for (int i = 0; i < 5; ++i) {
    double r[2], j[2];
    double* jacobians[] = {j};
    const double* parameters[] = {&rho};
    if (!factor.Evaluate(parameters, r, jacobians)) break;
    const double jj = j[0] * j[0] + j[1] * j[1];
    if (!(jj > 0)) break;
    const double step = (j[0] * r[0] + j[1] * r[1]) / jj;
    if (!(rho - step > 0)) break;
    rho -= step;
    if (std::abs(step) <= 1e-12 * rho) break;
  }
  return rho;
}

double host_information(const HostStereoFactor& factor, double inverse_depth) {
  double r[2], j[2];
  double* jacobians[] = {j};
  const double* parameters[] = {&inverse_depth};
  return factor.Evaluate(parameters, r, jacobians) ? j[0] * j[0] + j[1] * j[1] : 0.0;
}

}  // namespace lvio::stereo
