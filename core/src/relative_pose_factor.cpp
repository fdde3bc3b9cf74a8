#include "lvio/relative_pose_factor.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lvio {
namespace {

// The relative round-off, against a matrix's largest entry or eigenvalue, that symmetry and semi-definiteness
// checks accept: the window's estimates arrive through sums and inverses, not exactly symmetric.
constexpr double kRoundOff = 1e-9;

template <int N>
void check_symmetric(const Eigen::Matrix<double, N, N>& m, const std::string& what) {
  if (!m.allFinite()) throw std::invalid_argument(what + " has non-finite entries");
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > kRoundOff * m.cwiseAbs().maxCoeff())
    throw std::invalid_argument(what + " is not symmetric");
}

}  // namespace

Eigen::Matrix3d so3_right_jacobian_inverse(const Eigen::Vector3d& theta) {
  const double a = theta.norm();
  const double c = a < 1e-3 ? 1.0 / 12.0 + a * a / 720.0 : 1.0 / (a * a) - std::cos(a / 2) / (2 * a * std::sin(a / 2));
  const Eigen::Matrix3d K = skew(theta);
  return Eigen::Matrix3d::Identity() + 0.5 * K + c * K * K;
}

Vector6d relative_pose_error(const Eigen::Quaterniond& q_a, const Eigen::Vector3d& p_a, const Eigen::Quaterniond& q_b,
                             const Eigen::Vector3d& p_b, const Eigen::Quaterniond& q_ab, const Eigen::Vector3d& t_ab,
                             Eigen::Matrix<double, 6, 12>* jacobian) {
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

RelativePoseFactor::RelativePoseFactor(const Eigen::Isometry3d& T_a_b, const Matrix6d& sqrt_information)
    : t_ab_(T_a_b.translation()), q_ab_(Eigen::Quaterniond(T_a_b.rotation()).normalized()), L_(sqrt_information) {}

RelativePoseFactor::RelativePoseFactor(const Eigen::Isometry3d& T_a_b, double sigma_translation, double sigma_rotation)
    : RelativePoseFactor(T_a_b, diagonal_sqrt_information(sigma_translation, sigma_rotation)) {}

bool RelativePoseFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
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

Matrix6d RelativePoseFactor::diagonal_sqrt_information(double sigma_translation, double sigma_rotation) {
  if (!(sigma_translation > 0) || !(sigma_rotation > 0) || !std::isfinite(sigma_translation) ||
      !std::isfinite(sigma_rotation))
    throw std::invalid_argument("RelativePoseFactor: sigmas must be finite and > 0");
  Vector6d d;
  d << Eigen::Vector3d::Constant(1.0 / sigma_translation), Eigen::Vector3d::Constant(1.0 / sigma_rotation);
  return d.asDiagonal();
}

Matrix6d sqrt_information(const Matrix6d& information) {
  check_symmetric<6>(information, "information matrix");
  const Matrix6d info = 0.5 * (information + information.transpose());
  const Eigen::LLT<Matrix6d> llt(info);
  if (llt.info() == Eigen::Success) return llt.matrixU();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(info);
  const Vector6d d = eig.eigenvalues();
  if (d.minCoeff() < -kRoundOff * std::max(d.maxCoeff(), 0.0))
    throw std::invalid_argument("information matrix is not positive semi-definite (smallest eigenvalue " +
                                std::to_string(d.minCoeff()) + ")");
  return d.cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
}

Matrix6d relative_pose_information(const Eigen::Matrix<double, 12, 12>& joint_covariance,
                                   const Eigen::Isometry3d& T_world_a, const Eigen::Isometry3d& T_world_b,
                                   const RelativeInformationFloor& floor) {
  check_symmetric<12>(joint_covariance, "joint covariance");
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
