#pragma once
// A smooth synthetic trajectory with analytic derivatives and the IMU it implies:
//   p(t) = A∘sin(w∘t) + v0·t,   R(t) = R0·Exp(θ(t)) with θ(t) = a∘sin(u∘t)
// so a_world = −A∘w²∘sin(w∘t), ω_body = J_r(θ)·θ̇ (d/dt Exp(θ) = Exp(θ)[J_r(θ)θ̇]×), and the samples are
// f = Rᵀ(a_world − g) + b_a + n_a, ω = ω_body + b_g + n_g, with white noise of the given densities.
#include <random>
#include <vector>

#include "imu_samples.hpp"
#include "initializer.hpp"
#include "so3_jacobians.hpp"

namespace lvio::imu::test {

struct SyntheticMotion {
  Eigen::Vector3d A = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Ones(), v0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), u = Eigen::Vector3d::Ones();
  Eigen::Quaterniond R0 = Eigen::Quaterniond::Identity();
  Eigen::Vector3d g = Eigen::Vector3d(0, 0, -9.81007);  // in the world frame the test chooses
  Eigen::Vector3d ba = Eigen::Vector3d::Zero(), bg = Eigen::Vector3d::Zero();
  double acc_n = 0, gyr_n = 0;  // densities, m/s²/√Hz and rad/s/√Hz
  double rate_hz = 200;

  Eigen::Vector3d theta(double t) const { return a.cwiseProduct((u * t).array().sin().matrix()); }
  Eigen::Quaterniond rotation(double t) const { return (R0 * exp_quat(theta(t))).normalized(); }
  Eigen::Vector3d position(double t) const { return A.cwiseProduct((w * t).array().sin().matrix()) + v0 * t; }
  Eigen::Vector3d velocity(double t) const {
    return A.cwiseProduct(w).cwiseProduct((w * t).array().cos().matrix()) + v0;
  }
  Eigen::Vector3d accel_world(double t) const {
    return -A.cwiseProduct(w).cwiseProduct(w).cwiseProduct((w * t).array().sin().matrix());
  }
  Eigen::Vector3d omega_body(double t) const {
    const Eigen::Vector3d theta_dot = a.cwiseProduct(u).cwiseProduct((u * t).array().cos().matrix());
    return right_jacobian(theta(t)) * theta_dot;
  }

  // Samples at rate_hz from t0 to t1 seconds; stamps are t seconds in nanoseconds, plus `offset`.
  std::vector<StampedSample> samples(double t0, double t1, std::uint64_t seed, Timestamp offset = 0) const {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0, 1);
    const double sa = acc_n * std::sqrt(rate_hz), sg = gyr_n * std::sqrt(rate_hz);  // discrete std
    std::vector<StampedSample> out;
    const int count = static_cast<int>(std::round((t1 - t0) * rate_hz));
    for (int k = 0; k <= count; ++k) {
      const double t = t0 + k / rate_hz;
      const Eigen::Vector3d na(n(rng), n(rng), n(rng)), ng(n(rng), n(rng), n(rng));
      out.push_back({from_seconds(t) + offset,
                     rotation(t).conjugate() * (accel_world(t) - g) + ba + sa * na,
                     omega_body(t) + bg + sg * ng});
    }
    return out;
  }

  InitKeyframe keyframe(double t, Timestamp offset = 0) const { return {from_seconds(t) + offset, rotation(t), position(t)}; }
};

}  // namespace lvio::imu::test
