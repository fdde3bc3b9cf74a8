// The propagated 15×15 covariance against Monte Carlo: a sampled sensor (white noise per sample at the density's
// discrete equivalent, biases random-walking from the linearization point) integrated many times along one true
// motion. Errors are true minus preintegrated, δθ = Log(ΔR̂ᵀ ΔR_true), as the propagation defines them.
#include <gtest/gtest.h>

#include "lvio/so3.hpp"
#include "synthetic_imu.hpp"

namespace {
using namespace lvio;
using namespace lvio::imu;

TEST(PreintegrationCovariance, MatchesMonteCarloOfTheSampledSensor) {
  test::SyntheticMotion m;
  m.A = Eigen::Vector3d(0.6, 0.4, 0.2);
  m.w = Eigen::Vector3d(3.1, 2.3, 4.0);
  m.a = Eigen::Vector3d(0.5, 0.4, 0.7);
  m.u = Eigen::Vector3d(2.7, 3.3, 1.9);
  const auto clean = m.samples(0, 0.5, 1);  // noise-free, bias-free: the truth
  const NoiseDensities noise{0.1, 0.01, 0.05, 0.005};  // walks raised so the bias rows matter over 0.5 s
  const double dt = 1.0 / m.rate_hz;
  auto integrate = [&](const std::vector<StampedSample>& s) {
    Preintegration p(s[0].acc, s[0].gyr, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
    for (std::size_t k = 1; k < s.size(); ++k) p.push(dt, s[k].acc, s[k].gyr);
    return p;
  };
  const Preintegration truth = integrate(clean);
  const Matrix15 P = truth.covariance();

  std::mt19937_64 rng(2024);
  std::normal_distribution<double> n(0, 1);
  auto nvec = [&] { return Eigen::Vector3d(n(rng), n(rng), n(rng)); };
  const int runs = 2000;
  Matrix15 S = Matrix15::Zero();
  double nees = 0;
  const Eigen::LDLT<Matrix15> P_ldlt(P);
  for (int r = 0; r < runs; ++r) {
    std::vector<StampedSample> s = clean;
    Eigen::Vector3d ba = Eigen::Vector3d::Zero(), bg = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < s.size(); ++k) {
      auto& x = s[k];
      x.acc += ba + noise.acc_n / std::sqrt(dt) * nvec();
      x.gyr += bg + noise.gyr_n / std::sqrt(dt) * nvec();
      if (k + 1 == s.size()) break;  // the biases walk once per step, not after the last sample
      ba += noise.acc_w * std::sqrt(dt) * nvec();
      bg += noise.gyr_w * std::sqrt(dt) * nvec();
    }
    const Preintegration est = integrate(s);
    Eigen::Matrix<double, 15, 1> e;
    e.segment<3>(kP) = truth.delta_p() - est.delta_p();
    e.segment<3>(kR) = rotation_log(Eigen::Quaterniond(est.delta_q().conjugate() * truth.delta_q()));
    e.segment<3>(kV) = truth.delta_v() - est.delta_v();
    e.segment<3>(kBa) = ba;
    e.segment<3>(kBg) = bg;
    S += e * e.transpose() / runs;
    nees += e.dot(P_ldlt.solve(e)) / runs;
  }
  const char* names[] = {"p", "theta", "v", "ba", "bg"};
  for (int b = 0; b < 5; ++b) {
    const double ratio = S.block<3, 3>(3 * b, 3 * b).trace() / P.block<3, 3>(3 * b, 3 * b).trace();
    std::printf("[figures] %-5s Monte Carlo / propagated variance %.3f\n", names[b], ratio);
    EXPECT_GT(ratio, 0.85) << names[b];
    EXPECT_LT(ratio, 1.15) << names[b];
  }
  std::printf("[figures] NEES %.2f (15 expected)\n", nees);
  EXPECT_GT(nees, 13.5);
  EXPECT_LT(nees, 16.5);
}

}  // namespace
