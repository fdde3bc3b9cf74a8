#include "reprojection_factor.hpp"

namespace lvio::stereo {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// d(q_delta ⊗ q)/dδ at δ = 0 for Ceres' EigenQuaternionManifold, rows in (x, y, z, w) order.
Eigen::Matrix<double, 4, 3> plus_jacobian(const Eigen::Quaterniond& q) {
  Eigen::Matrix<double, 4, 3> P;
  const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
  P << w, z, -y,  //
      -z, w, x,   //
      y, -x, w,   //
      -x, -y, -z;
  return P;
}

// Writes the 2×4 ambient Jacobian of a rotation block from the 2×3 Jacobian w.r.t. a left rotation vector θ.
// The manifold's δ is half of θ (q_delta = [sin|δ| δ/|δ|, cos|δ|]), hence the factor 2.
void write_rotation_jacobian(const Eigen::Matrix<double, 2, 3>& d_theta, const Eigen::Quaterniond& q, double* out) {
  Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> J(out);
  J = 2.0 * d_theta * plus_jacobian(q).transpose();
}

}  // namespace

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
  if (jacobians[0]) write_rotation_jacobian(-J_w * skew(RP), Eigen::Quaterniond(q_h), jacobians[0]);
  using Map23 = Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>>;
  if (jacobians[1]) Map23{jacobians[1]} = J_w;
  if (jacobians[2])
    write_rotation_jacobian(Jp * R_bt_.transpose() * R_t.transpose() * skew(d_w), Eigen::Quaterniond(q_t),
                            jacobians[2]);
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

}  // namespace lvio::stereo
