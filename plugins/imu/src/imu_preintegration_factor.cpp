#include "imu_preintegration_factor.hpp"

#include <ceres/manifold.h>

#include "lvio/so3.hpp"
#include "so3_jacobians.hpp"

namespace lvio::imu {
namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
using Jac15x3 = Eigen::Matrix<double, 15, 3, Eigen::RowMajor>;
using Jac15x4 = Eigen::Matrix<double, 15, 4, Eigen::RowMajor>;

}  // namespace

ImuPreintegrationFactor::ImuPreintegrationFactor(std::shared_ptr<const Preintegration> pre, double gravity_magnitude)
    : pre_(std::move(pre)), g_(gravity_magnitude) {
  const Matrix15 info = pre_->covariance().inverse();
  // Symmetrize first: the propagated covariance carries rounding asymmetry that LLT would silently ignore.
  sqrt_info_ = Eigen::LLT<Matrix15>(0.5 * (info + info.transpose())).matrixL().transpose();
}

bool ImuPreintegrationFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  const Eigen::Quaterniond qi = Eigen::Map<const Eigen::Quaterniond>(x[0]).normalized();
  const Eigen::Quaterniond qj = Eigen::Map<const Eigen::Quaterniond>(x[5]).normalized();
  const Eigen::Map<const Vec3> pi(x[1]), vi(x[2]), bai(x[3]), bgi(x[4]);
  const Eigen::Map<const Vec3> pj(x[6]), vj(x[7]), baj(x[8]), bgj(x[9]), dir(x[10]);
  const Preintegration& pre = *pre_;
  const double T = pre.sum_dt();
  const Vec3 g = g_ * dir;
  const Vec3 dbg = bgi - pre.linearized_bg();
  const Mat3 Jp_ba = pre.jacobian().block<3, 3>(kP, kBa), Jp_bg = pre.jacobian().block<3, 3>(kP, kBg);
  const Mat3 Jv_ba = pre.jacobian().block<3, 3>(kV, kBa), Jv_bg = pre.jacobian().block<3, 3>(kV, kBg);
  const Mat3 JR_bg = pre.jacobian().block<3, 3>(kR, kBg);
  const NavState d = pre.corrected(bai, bgi);

  const Mat3 RiT = qi.toRotationMatrix().transpose();
  const Vec3 a_p = pj - pi - vi * T - 0.5 * g * T * T;
  const Vec3 a_v = vj - vi - g * T;
  const Eigen::Quaterniond e = d.q.conjugate() * qi.conjugate() * qj;
  Eigen::Matrix<double, 15, 1> r;
  r.segment<3>(kP) = RiT * a_p - d.p;
  r.segment<3>(kR) = rotation_log(e);
  r.segment<3>(kV) = RiT * a_v - d.v;
  r.segment<3>(kBa) = baj - bai;
  r.segment<3>(kBg) = bgj - bgi;
  Eigen::Map<Eigen::Matrix<double, 15, 1>> out(residuals);
  out = sqrt_info_ * r;
  if (!jacobians) return true;

  const Vec3 rR = r.segment<3>(kR);
  const Mat3 Jl_inv = left_jacobian_inverse(rR);
  const Mat3 I = Mat3::Identity();
  auto block = [&](int k) { return Eigen::Map<Jac15x3>(jacobians[k]); };
  if (jacobians[0]) {  // q_i, world-frame perturbation R_i ← Exp(φ) R_i
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kP, 0) = RiT * skew(a_p);
    J.block<3, 3>(kR, 0) = -Jl_inv * d.q.toRotationMatrix().transpose() * RiT;
    J.block<3, 3>(kV, 0) = RiT * skew(a_v);
    Eigen::Map<Jac15x4> out_q(jacobians[0]);
    out_q = sqrt_info_ * rotation_jacobian_to_ambient<15>(J, x[0]);
  }
  if (jacobians[1]) {
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kP, 0) = -RiT;
    block(1) = sqrt_info_ * J;
  }
  if (jacobians[2]) {
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kP, 0) = -RiT * T;
    J.block<3, 3>(kV, 0) = -RiT;
    block(2) = sqrt_info_ * J;
  }
  if (jacobians[3]) {
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kP, 0) = -Jp_ba;
    J.block<3, 3>(kV, 0) = -Jv_ba;
    J.block<3, 3>(kBa, 0) = -I;
    block(3) = sqrt_info_ * J;
  }
  if (jacobians[4]) {
    // ΔR̂(b) = ΔR̂ Exp(J_R·δb_g): a change ε of b_g turns ΔR̂ by Exp(J_r(J_R δb_g) J_R ε) on the right.
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kP, 0) = -Jp_bg;
    J.block<3, 3>(kR, 0) = -Jl_inv * right_jacobian(JR_bg * dbg) * JR_bg;
    J.block<3, 3>(kV, 0) = -Jv_bg;
    J.block<3, 3>(kBg, 0) = -I;
    block(4) = sqrt_info_ * J;
  }
  if (jacobians[5]) {  // q_j: Exp(r) Exp(R_jᵀ φ)
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kR, 0) = right_jacobian_inverse(rR) * qj.toRotationMatrix().transpose();
    Eigen::Map<Jac15x4> out_q(jacobians[5]);
    out_q = sqrt_info_ * rotation_jacobian_to_ambient<15>(J, x[5]);
  }
  if (jacobians[6]) {
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kP, 0) = RiT;
    block(6) = sqrt_info_ * J;
  }
  if (jacobians[7]) {
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kV, 0) = RiT;
    block(7) = sqrt_info_ * J;
  }
  if (jacobians[8]) {
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kBa, 0) = I;
    block(8) = sqrt_info_ * J;
  }
  if (jacobians[9]) {
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kBg, 0) = I;
    block(9) = sqrt_info_ * J;
  }
  if (jacobians[10]) {  // the ambient direction: g = |g|·d enters linearly; Ceres applies the sphere's PlusJacobian
    Jac15x3 J = Jac15x3::Zero();
    J.block<3, 3>(kP, 0) = -0.5 * T * T * g_ * RiT;
    J.block<3, 3>(kV, 0) = -T * g_ * RiT;
    block(10) = sqrt_info_ * J;
  }
  return true;
}

}  // namespace lvio::imu
