#include "preintegration.hpp"

#include "so3_jacobians.hpp"

namespace lvio::imu {
namespace {

// The mid-point rule's error on a step's mean rate, -dt1²·f''/12, with f'' the second divided difference of the
// step's two samples and the one before, as a variance per axis. The difference's own share of the white sensor
// noise (density n) is taken out, so that a smooth signal sampled fast adds nothing and a coarse one (10 Hz OXTS
// on a car) adds what its samples show of the motion between them.
Eigen::Vector3d discretization_variance(const Eigen::Vector3d& f_before, const Eigen::Vector3d& f0,
                                        const Eigen::Vector3d& f1, double dt0, double dt1, double n) {
  const double c = dt1 * dt1 / (6 * (dt0 + dt1));  // dt1²/12 · 2/(dt0 + dt1)
  const Eigen::Vector3d e = c * ((f1 - f0) / dt1 - (f0 - f_before) / dt0);
  const double sample_variance = 2 * n * n / (dt0 + dt1);
  const double noise =
      c * c * sample_variance * (1 / (dt1 * dt1) + (1 / dt0 + 1 / dt1) * (1 / dt0 + 1 / dt1) + 1 / (dt0 * dt0));
  return (e.array().square() - noise).max(0.0).matrix();
}

}  // namespace

Preintegration::Preintegration(const Eigen::Vector3d& acc0, const Eigen::Vector3d& gyr0, const Eigen::Vector3d& ba,
                               const Eigen::Vector3d& bg, const NoiseDensities& noise)
    : noise_(noise), acc0_(acc0), gyr0_(gyr0), ba_(ba), bg_(bg) {
  reset();
}

void Preintegration::reset() {
  acc_prev_ = acc0_;
  gyr_prev_ = gyr0_;
  dt_before_ = 0;
  sum_dt_ = 0;
  delta_p_.setZero();
  delta_v_.setZero();
  delta_q_.setIdentity();
  jacobian_.setIdentity();
  covariance_.setZero();
}

void Preintegration::push(double dt, const Eigen::Vector3d& acc, const Eigen::Vector3d& gyr) {
  steps_.push_back({dt, acc, gyr});
  integrate(steps_.back());
}

void Preintegration::repropagate(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) {
  ba_ = ba;
  bg_ = bg;
  reset();
  for (const auto& s : steps_) integrate(s);
}

void Preintegration::integrate(const Step& s) {
  using Eigen::Matrix3d;
  const double dt = s.dt;
  const Matrix3d I = Matrix3d::Identity();
  const Eigen::Vector3d w = 0.5 * (gyr_prev_ + s.gyr) - bg_;
  const Eigen::Vector3d a0 = acc_prev_ - ba_, a1 = s.acc - ba_;
  const Matrix3d R0 = delta_q_.toRotationMatrix();
  const Eigen::Quaterniond q1 = (delta_q_ * exp_quat(w * dt)).normalized();
  const Matrix3d R1 = q1.toRotationMatrix();
  const Eigen::Vector3d acc_mid = 0.5 * (R0 * a0 + R1 * a1);
  delta_p_ += delta_v_ * dt + 0.5 * acc_mid * dt * dt;
  delta_v_ += acc_mid * dt;
  delta_q_ = q1;

  // Linearized error dynamics of the mid-point step (VINS-Mono, integration_base.h).
  const Matrix3d Wx = skew(w), A0x = skew(a0), A1x = skew(a1);
  const Matrix3d Rw = I - Wx * dt;
  Matrix15 F = Matrix15::Identity();
  F.block<3, 3>(kP, kR) = -0.25 * R0 * A0x * dt * dt - 0.25 * R1 * A1x * Rw * dt * dt;
  F.block<3, 3>(kP, kV) = I * dt;
  F.block<3, 3>(kP, kBa) = -0.25 * (R0 + R1) * dt * dt;
  F.block<3, 3>(kP, kBg) = 0.25 * R1 * A1x * dt * dt * dt;
  F.block<3, 3>(kR, kR) = Rw;
  F.block<3, 3>(kR, kBg) = -I * dt;
  F.block<3, 3>(kV, kR) = -0.5 * R0 * A0x * dt - 0.5 * R1 * A1x * Rw * dt;
  F.block<3, 3>(kV, kBa) = -0.5 * (R0 + R1) * dt;
  F.block<3, 3>(kV, kBg) = 0.5 * R1 * A1x * dt * dt;

  // Noise inputs [n_a0, n_g0, n_a1, n_g1, n_ba, n_bg].
  Eigen::Matrix<double, 15, 18> V = Eigen::Matrix<double, 15, 18>::Zero();
  V.block<3, 3>(kP, 0) = 0.25 * R0 * dt * dt;
  V.block<3, 3>(kP, 3) = -0.125 * R1 * A1x * dt * dt * dt;
  V.block<3, 3>(kP, 6) = 0.25 * R1 * dt * dt;
  V.block<3, 3>(kP, 9) = V.block<3, 3>(kP, 3);
  V.block<3, 3>(kR, 3) = 0.5 * I * dt;
  V.block<3, 3>(kR, 9) = 0.5 * I * dt;
  V.block<3, 3>(kV, 0) = 0.5 * R0 * dt;
  V.block<3, 3>(kV, 3) = -0.25 * R1 * A1x * dt * dt;
  V.block<3, 3>(kV, 6) = 0.5 * R1 * dt;
  V.block<3, 3>(kV, 9) = V.block<3, 3>(kV, 3);
  V.block<3, 3>(kBa, 12) = I * dt;
  V.block<3, 3>(kBg, 15) = I * dt;

  // Discrete variances from the densities. Each sample enters two mid-point steps, half each time; treating the
  // halves as independent would halve the integrated white noise, so each half carries 2σ²/dt and the sum over a
  // window matches the continuous σ²·T. The bias walk accumulates σ_w²·dt per step.
  Eigen::Matrix<double, 18, 1> q;
  const double na = 2 * noise_.acc_n * noise_.acc_n / dt, ng = 2 * noise_.gyr_n * noise_.gyr_n / dt;
  q << Eigen::Vector3d::Constant(na), Eigen::Vector3d::Constant(ng), Eigen::Vector3d::Constant(na),
      Eigen::Vector3d::Constant(ng), Eigen::Vector3d::Constant(noise_.acc_w * noise_.acc_w / dt),
      Eigen::Vector3d::Constant(noise_.gyr_w * noise_.gyr_w / dt);
  // The rule's own error, from the second step on (the first has no sample before it); added to both halves, twice
  // over, so that their mean carries it once.
  if (dt_before_ > 0) {
    const Eigen::Vector3d da = discretization_variance(acc_before_, acc_prev_, s.acc, dt_before_, dt, noise_.acc_n);
    const Eigen::Vector3d dg = discretization_variance(gyr_before_, gyr_prev_, s.gyr, dt_before_, dt, noise_.gyr_n);
    q.segment<3>(0) += 2 * da;
    q.segment<3>(6) += 2 * da;
    q.segment<3>(3) += 2 * dg;
    q.segment<3>(9) += 2 * dg;
  }
  jacobian_ = F * jacobian_;
  covariance_ = F * covariance_ * F.transpose() + V * q.asDiagonal() * V.transpose();

  acc_before_ = acc_prev_;
  gyr_before_ = gyr_prev_;
  dt_before_ = dt;
  acc_prev_ = s.acc;
  gyr_prev_ = s.gyr;
  sum_dt_ += dt;
}

NavState Preintegration::corrected(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) const {
  const Eigen::Vector3d dba = ba - ba_, dbg = bg - bg_;
  NavState d;
  d.q = (delta_q_ * exp_quat(jacobian_.block<3, 3>(kR, kBg) * dbg)).normalized();
  d.p = delta_p_ + jacobian_.block<3, 3>(kP, kBa) * dba + jacobian_.block<3, 3>(kP, kBg) * dbg;
  d.v = delta_v_ + jacobian_.block<3, 3>(kV, kBa) * dba + jacobian_.block<3, 3>(kV, kBg) * dbg;
  return d;
}

NavState Preintegration::predict(const NavState& s, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg,
                                 const Eigen::Vector3d& g) const {
  const NavState d = corrected(ba, bg);
  const double T = sum_dt_;
  NavState e;
  e.q = (s.q * d.q).normalized();
  e.p = s.p + s.v * T + 0.5 * g * T * T + s.q * d.p;
  e.v = s.v + g * T + s.q * d.v;
  return e;
}

}  // namespace lvio::imu
