#pragma once
// A measured relative pose T_a_b of two keyframes a and b, the estimate of T_a⁻¹·T_b (odometry, the sliding
// window's estimate of consecutive keyframes, a loop closure):
//
//   e = [ R_aᵀ (p_b − p_a) − t_ab ;  Log(R_abᵀ R_aᵀ R_b) ],   r = L · e,   LᵀL = Λ (6×6 information of e)
//
// e's first half is the position error in frame a (m), its second the rotation error (rad). Parameter blocks:
// a's rotation (quaternion x, y, z, w), a's position, b's rotation, b's position. Analytic Jacobians: pose
// graphs of thousands of keyframes evaluate it thousands of times per iteration.
#include <ceres/sized_cost_function.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lvio/so3.hpp"

namespace lvio {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Jr⁻¹(θ), the inverse right Jacobian of SO(3): Log(Exp(θ)·Exp(ω)) ≈ θ + Jr⁻¹(θ)·ω (Forster et al., "On-Manifold
// Preintegration", TRO 2017, eq. 8). Its [θ]×² coefficient 1/|θ|² − (1 + cos|θ|)/(2|θ| sin|θ|) is written with
// cot(|θ|/2) so it stays finite up to |θ| = π; below 1e-3 rad the series 1/12 + |θ|²/720 avoids cancellation.
inline Eigen::Matrix3d so3_right_jacobian_inverse(const Eigen::Vector3d& theta) {
  const double a = theta.norm();
  const double c = a < 1e-3 ? 1.0 / 12.0 + a * a / 720.0 : 1.0 / (a * a) - std::cos(a / 2) / (2 * a * std::sin(a / 2));
  const Eigen::Matrix3d K = skew(theta);
  return Eigen::Matrix3d::Identity() + 0.5 * K + c * K * K;
}

// e (above, without L) and optionally its 6×12 Jacobian in the tangent [φ_a, p_a, φ_b, p_b], φ the world-frame
// rotation vector of a perturbation R ← Exp(φ)·R and p the world position.
inline Vector6d relative_pose_error(const Eigen::Quaterniond& q_a, const Eigen::Vector3d& p_a,
                                    const Eigen::Quaterniond& q_b, const Eigen::Vector3d& p_b,
                                    const Eigen::Quaterniond& q_ab, const Eigen::Vector3d& t_ab,
                                    Eigen::Matrix<double, 6, 12>* jacobian = nullptr) {
  const Eigen::Matrix3d Ra_t = q_a.toRotationMatrix().transpose();
  const Eigen::Vector3d d = p_b - p_a;
  Vector6d e;
  e.head<3>() = Ra_t * d - t_ab;
  e.tail<3>() = rotation_log(Eigen::Quaterniond(q_ab.conjugate() * q_a.conjugate() * q_b));
  if (jacobian) {
    // R_a ← Exp(φ)R_a turns R_aᵀd into R_aᵀ(d + d×φ); either rotation's perturbation enters the rotation error
    // on the right as ±R_bᵀφ, hence Jr⁻¹.
    const Eigen::Matrix3d Jr_inv_Rb_t = so3_right_jacobian_inverse(e.tail<3>()) * q_b.toRotationMatrix().transpose();
    Eigen::Matrix<double, 6, 12>& J = *jacobian;
    J.setZero();
    J.block<3, 3>(0, 0) = Ra_t * skew(d);
    J.block<3, 3>(0, 3) = -Ra_t;
    J.block<3, 3>(0, 9) = Ra_t;
    J.block<3, 3>(3, 0) = -Jr_inv_Rb_t;
    J.block<3, 3>(3, 6) = Jr_inv_Rb_t;
  }
  return e;
}

class RelativePoseFactor final : public ceres::SizedCostFunction<6, 4, 3, 4, 3> {
 public:
  // sqrt_information is L; any L with LᵀL = Λ will do (sqrt_information() below makes one).
  RelativePoseFactor(const Eigen::Isometry3d& T_a_b, const Matrix6d& sqrt_information)
      : t_ab_(T_a_b.translation()), q_ab_(Eigen::Quaterniond(T_a_b.rotation()).normalized()), L_(sqrt_information) {}
  // Independent noise: σ_t (m) on each position axis, σ_r (rad) on each rotation axis.
  RelativePoseFactor(const Eigen::Isometry3d& T_a_b, double sigma_translation, double sigma_rotation)
      : RelativePoseFactor(T_a_b, diagonal_sqrt_information(sigma_translation, sigma_rotation)) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::Quaterniond> q_a(parameters[0]), q_b(parameters[2]);
    const Eigen::Map<const Eigen::Vector3d> p_a(parameters[1]), p_b(parameters[3]);
    Eigen::Matrix<double, 6, 12> J;
    const bool want_jacobian = jacobians && (jacobians[0] || jacobians[1] || jacobians[2] || jacobians[3]);
    Eigen::Map<Vector6d>{residuals} =
        L_ * relative_pose_error(q_a, p_a, q_b, p_b, q_ab_, t_ab_, want_jacobian ? &J : nullptr);
    if (!want_jacobian) return true;
    const Eigen::Matrix<double, 6, 12> LJ = L_ * J;
    using Map64 = Eigen::Map<Eigen::Matrix<double, 6, 4, Eigen::RowMajor>>;
    using Map63 = Eigen::Map<Eigen::Matrix<double, 6, 3, Eigen::RowMajor>>;
    if (jacobians[0]) Map64{jacobians[0]} = rotation_jacobian_to_ambient<6>(LJ.block<6, 3>(0, 0), parameters[0]);
    if (jacobians[1]) Map63{jacobians[1]} = LJ.block<6, 3>(0, 3);
    if (jacobians[2]) Map64{jacobians[2]} = rotation_jacobian_to_ambient<6>(LJ.block<6, 3>(0, 6), parameters[2]);
    if (jacobians[3]) Map63{jacobians[3]} = LJ.block<6, 3>(0, 9);
    return true;
  }

  const Matrix6d& sqrt_information() const { return L_; }

  static Matrix6d diagonal_sqrt_information(double sigma_translation, double sigma_rotation) {
    if (!(sigma_translation > 0) || !(sigma_rotation > 0) || !std::isfinite(sigma_translation) ||
        !std::isfinite(sigma_rotation))
      throw std::invalid_argument("RelativePoseFactor: sigmas must be finite and > 0");
    Vector6d d;
    d << Eigen::Vector3d::Constant(1.0 / sigma_translation), Eigen::Vector3d::Constant(1.0 / sigma_rotation);
    return d.asDiagonal();
  }

 private:
  Eigen::Vector3d t_ab_;
  Eigen::Quaterniond q_ab_;
  Matrix6d L_;
};

namespace detail {
// The relative round-off, against a matrix's largest entry or eigenvalue, that symmetry and semi-definiteness
// checks accept: the window's estimates arrive through sums and inverses, not exactly symmetric.
inline constexpr double kRoundOff = 1e-9;

template <int N>
void check_symmetric(const Eigen::Matrix<double, N, N>& m, const std::string& what) {
  if (!m.allFinite()) throw std::invalid_argument(what + " has non-finite entries");
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > kRoundOff * m.cwiseAbs().maxCoeff())
    throw std::invalid_argument(what + " is not symmetric");
}
}  // namespace detail

// Upper-triangular L with LᵀL = Λ (Cholesky), or D^½Vᵀ from Λ = VDVᵀ when Λ is only semi-definite. Throws
// std::invalid_argument when Λ is not finite, not symmetric, or has an eigenvalue below −1e-9·(its largest).
inline Matrix6d sqrt_information(const Matrix6d& information) {
  detail::check_symmetric<6>(information, "information matrix");
  const Matrix6d info = 0.5 * (information + information.transpose());
  const Eigen::LLT<Matrix6d> llt(info);
  if (llt.info() == Eigen::Success) return llt.matrixU();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(info);
  const Vector6d d = eig.eigenvalues();
  if (d.minCoeff() < -detail::kRoundOff * std::max(d.maxCoeff(), 0.0))
    throw std::invalid_argument("information matrix is not positive semi-definite (smallest eigenvalue " +
                                std::to_string(d.minCoeff()) + ")");
  return d.cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
}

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
inline Matrix6d relative_pose_information(const Eigen::Matrix<double, 12, 12>& joint_covariance,
                                          const Eigen::Isometry3d& T_world_a, const Eigen::Isometry3d& T_world_b,
                                          const RelativeInformationFloor& floor = {}) {
  detail::check_symmetric<12>(joint_covariance, "joint covariance");
  if (!(floor.sigma_translation > 0) || !(floor.sigma_rotation > 0))
    throw std::invalid_argument("relative_pose_information: floor sigmas must be > 0");
  const Eigen::Quaterniond q_a(T_world_a.rotation()), q_b(T_world_b.rotation());
  const Eigen::Isometry3d T_a_b = T_world_a.inverse() * T_world_b;
  Eigen::Matrix<double, 6, 12> J;
  relative_pose_error(q_a, T_world_a.translation(), q_b, T_world_b.translation(), Eigen::Quaterniond(T_a_b.rotation()),
                      T_a_b.translation(), &J);
  const Matrix6d cov = J * (0.5 * (joint_covariance + joint_covariance.transpose())) * J.transpose();
  Vector6d to_floor_units;
  to_floor_units << Eigen::Vector3d::Constant(1.0 / floor.sigma_translation),
      Eigen::Vector3d::Constant(1.0 / floor.sigma_rotation);
  const Matrix6d S = to_floor_units.asDiagonal() * cov * to_floor_units.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (S + S.transpose()));
  const Vector6d inv = eig.eigenvalues().cwiseMax(1.0).cwiseInverse();
  const Matrix6d S_inv = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  return to_floor_units.asDiagonal() * S_inv * to_floor_units.asDiagonal();
}

}  // namespace lvio
