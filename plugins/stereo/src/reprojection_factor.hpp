#pragma once
// The visual residual: a landmark stored as inverse depth along its bearing in the host keyframe's left camera,
// reprojected into a target camera (left or right) of another keyframe. Analytic Jacobians because these are the
// bulk of the problem (hundreds per keyframe) and autodiff through the whole chain costs several times more.
#include <ceres/sized_cost_function.h>

#include <Eigen/Geometry>

namespace lvio::stereo {

// Pinhole intrinsics of the undistorted (ideal) image the measurements live in.
struct PinholeK {
  double fx = 1, fy = 1, cx = 0, cy = 0;
};

// r = (π(K, T_cam_body_t · T_world_body_t⁻¹ · T_world_body_h · T_body_cam_h · b/ρ) − u) / σ, in pixels over σ.
// Parameter blocks: host rotation (x,y,z,w), host position, target rotation, target position, inverse depth.
// Rotation Jacobians are 4-wide for Ceres: the tangent Jacobian of EigenQuaternionManifold (Plus(q, δ) =
// [δ, 1]·q to first order, a left perturbation of angle 2δ) times the pseudo-inverse of its PlusJacobian, which is
// its transpose because PlusJacobian has orthonormal columns at a unit quaternion.
class ReprojectionFactor final : public ceres::SizedCostFunction<2, 4, 3, 4, 3, 1> {
 public:
  ReprojectionFactor(const Eigen::Vector3d& host_bearing, const Eigen::Vector2d& measured, const PinholeK& k,
                     const Eigen::Isometry3d& T_body_host_cam, const Eigen::Isometry3d& T_body_target_cam,
                     double sigma_px);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d bearing_;  // (x, y, 1) undistorted normalized coordinates in the host camera
  Eigen::Vector2d measured_;
  PinholeK k_;
  Eigen::Matrix3d R_bh_, R_bt_;
  Eigen::Vector3d t_bh_, t_bt_;
  double inv_sigma_;
};

// The same landmark seen by the host keyframe's own right camera: the pose cancels, so it constrains the inverse
// depth alone. This is what carries metric scale into a stereo-only window.
class HostStereoFactor final : public ceres::SizedCostFunction<2, 1> {
 public:
  HostStereoFactor(const Eigen::Vector3d& host_bearing, const Eigen::Vector2d& measured, const PinholeK& k,
                   const Eigen::Isometry3d& T_right_left, double sigma_px);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d bearing_;
  Eigen::Vector2d measured_;
  PinholeK k_;
  Eigen::Matrix3d R_rl_;
  Eigen::Vector3d t_rl_;
  double inv_sigma_;
};

// The inverse depth at which `factor` is smallest, by Gauss-Newton from `inverse_depth` (a triangulation, which
// minimizes a distance between rays rather than the factor's pixel error); it stops at the last valid value.
double best_fit_inverse_depth(const HostStereoFactor& factor, double inverse_depth);
// The factor's information on the inverse depth at `inverse_depth` (JᵀJ of the whitened residual, 1/(1/m)²); 0
// where it cannot be evaluated.
double host_information(const HostStereoFactor& factor, double inverse_depth);

// Whitened pixel residual and its Jacobian with respect to the point in the camera frame.
bool project_residual(const Eigen::Vector3d& P, const PinholeK& k, const Eigen::Vector2d& measured,
                      double inv_sigma, double* residuals, Eigen::Matrix<double, 2, 3>* J);

}  // namespace lvio::stereo
