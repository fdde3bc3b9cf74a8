#pragma once
// A measured relative pose T_a_b of two keyframes a and b, the estimate of T_a⁻¹·T_b (odometry, the sliding
// window's estimate of consecutive keyframes, a loop closure):
//
//   e = [ R_aᵀ (p_b − p_a) − t_ab ;  Log(R_abᵀ R_aᵀ R_b) ],   r = L · e,   LᵀL = Λ (6×6 information of e)
//
// e's first half is the position error in frame a (m), its second the rotation error (rad). Parameter blocks:
// a's rotation (quaternion x, y, z, w), a's position, b's rotation, b's position. Analytic Jacobians: pose
// graphs of thousands of keyframes evaluate it thousands of times per iteration.
//
// The bodies are in core/src/relative_pose_factor.cpp: this header reaches every plugin through the pose graph,
// and Eigen's eigen-solvers, inline here, made each of them several times slower to compile.
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "lvio/so3.hpp"

namespace lvio {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Jr⁻¹(θ), the inverse right Jacobian of SO(3): Log(Exp(θ)·Exp(ω)) ≈ θ + Jr⁻¹(θ)·ω (Forster et al., "On-Manifold
// Preintegration", TRO 2017, eq. 8). Its [θ]×² coefficient 1/|θ|² − (1 + cos|θ|)/(2|θ| sin|θ|) is written with
// cot(|θ|/2) so it stays finite up to |θ| = π; below 1e-3 rad the series 1/12 + |θ|²/720 avoids cancellation.
Eigen::Matrix3d so3_right_jacobian_inverse(const Eigen::Vector3d& theta);

// e (above, without L) and optionally its 6×12 Jacobian in the tangent [φ_a, p_a, φ_b, p_b], φ the world-frame
// rotation vector of a perturbation R ← Exp(φ)·R and p the world position.
Vector6d relative_pose_error(const Eigen::Quaterniond& q_a, const Eigen::Vector3d& p_a, const Eigen::Quaterniond& q_b,
                             const Eigen::Vector3d& p_b, const Eigen::Quaterniond& q_ab, const Eigen::Vector3d& t_ab,
                             Eigen::Matrix<double, 6, 12>* jacobian = nullptr);

class RelativePoseFactor final : public ceres::SizedCostFunction<6, 4, 3, 4, 3> {
 public:
  // sqrt_information is L; any L with LᵀL = Λ will do (sqrt_information() below makes one).
  RelativePoseFactor(const Eigen::Isometry3d& T_a_b, const Matrix6d& sqrt_information);
  // Independent noise: σ_t (m) on each position axis, σ_r (rad) on each rotation axis.
  RelativePoseFactor(const Eigen::Isometry3d& T_a_b, double sigma_translation, double sigma_rotation);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  const Matrix6d& sqrt_information() const { return L_; }

  // Throws std::invalid_argument unless both sigmas are finite and > 0.
  static Matrix6d diagonal_sqrt_information(double sigma_translation, double sigma_rotation);

 private:
  Eigen::Vector3d t_ab_;
  Eigen::Quaterniond q_ab_;
  Matrix6d L_;
};

// Upper-triangular L with LᵀL = Λ (Cholesky), or D^½Vᵀ from Λ = VDVᵀ when Λ is only semi-definite. Throws
// std::invalid_argument when Λ is not finite, not symmetric, or has an eigenvalue below −1e-9·(its largest).
Matrix6d sqrt_information(const Matrix6d& information);

// Standard deviations below which relative_pose_information() does not trust a direction.
struct RelativeInformationFloor {
  double sigma_translation = 1e-3;  // m
  double sigma_rotation = 1e-4;     // rad
};

// Λ of the relative pose T_a⁻¹·T_b (in e's order: position, rotation) from the joint covariance Σ of the two
// poses by first-order propagation, Λ = (J Σ Jᵀ)⁻¹ with J relative_pose_error()'s Jacobian at the estimate itself.
// Σ's tangent order is [φ_a, p_a, φ_b, p_b]: φ the world-frame rotation vector of R ← Exp(φ)·R in rad, p the
// world position in m. Ceres' EigenQuaternionManifold tangent is φ/2, so a covariance from ceres::Covariance
// needs its rotation rows and columns doubled first. Fallback for a singular (or round-off indefinite) Σ: in
// units of the floor (J Σ Jᵀ scaled by 1/σ_t on position rows and columns, 1/σ_r on rotation ones) every
// eigenvalue below 1 is raised to 1, so a direction the window held fixed gets the floor's finite information
// instead of an infinite one, and a Σ above the floor comes back as the exact inverse. Throws
// std::invalid_argument when Σ is not finite or not symmetric.
Matrix6d relative_pose_information(const Eigen::Matrix<double, 12, 12>& joint_covariance,
                                   const Eigen::Isometry3d& T_world_a, const Eigen::Isometry3d& T_world_b,
                                   const RelativeInformationFloor& floor = {});

}  // namespace lvio
