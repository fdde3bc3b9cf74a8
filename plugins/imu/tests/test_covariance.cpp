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

// Coarse samples of a moving body: the mid-point rule's own error is not sensor noise, and at 10 Hz it dwarfs a good
// sensor's. The samples are exact but 10 Hz, the truth is the motion's own deltas (analytic), and the normalized error
// of the preintegrated [δp, δθ, δv] against the propagated covariance must be of the order of its 9 dimensions, over
// one-second windows of a vibrating, turning drive at random times.
TEST(PreintegrationCovariance, CoversTheMidpointRulesErrorAtTenHertz) {
  const NoiseDensities noise{0.002, 0.0002, 1e-5, 1e-6};  // its noise alone would call the 10 Hz deltas exact
  constexpr double kTwoPi = 2 * 3.14159265358979323846;
  test::SyntheticMotion m;
  m.A = Eigen::Vector3d(0.05, 0.03, 0.02);  // m: 1.7-2.3 Hz, up to 6 m/s²
  m.w = kTwoPi * Eigen::Vector3d(1.7, 2.3, 1.3);
  m.v0 = Eigen::Vector3d(10, 0, 0);
  m.a = Eigen::Vector3d(0.03, 0.02, 0.05);  // rad: 0.7-1.9 Hz
  m.u = kTwoPi * Eigen::Vector3d(1.1, 1.9, 0.7);
  m.rate_hz = 10;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> start(0, 20);
  const int runs = 300;
  double nees = 0;
  for (int r = 0; r < runs; ++r) {
    const double t0 = start(rng), t1 = t0 + 1.0, T = t1 - t0;
    const auto s = m.samples(t0, t1, static_cast<std::uint64_t>(r));
    Preintegration p(s[0].acc, s[0].gyr, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
    for (std::size_t k = 1; k < s.size(); ++k) p.push(1.0 / m.rate_hz, s[k].acc, s[k].gyr);
    const Eigen::Quaterniond R0 = m.rotation(t0);
    const Eigen::Vector3d v0 = m.velocity(t0);
    Eigen::Matrix<double, 9, 1> e;
    e.segment<3>(kP) = R0.conjugate() * (m.position(t1) - m.position(t0) - v0 * T - 0.5 * m.g * T * T) - p.delta_p();
    e.segment<3>(kR) = rotation_log(Eigen::Quaterniond(p.delta_q().conjugate() * R0.conjugate() * m.rotation(t1)));
    e.segment<3>(kV) = R0.conjugate() * (m.velocity(t1) - v0 - m.g * T) - p.delta_v();
    const Eigen::Matrix<double, 9, 9> P = p.covariance().topLeftCorner<9, 9>();
    nees += e.dot(P.ldlt().solve(e)) / runs;
  }
  std::printf("[figures] 10 Hz samples of a vibrating drive: NEES %.2f (9 expected)\n", nees);
  EXPECT_GT(nees, 9.0 / 3);
  EXPECT_LT(nees, 9.0 * 3);
}

}  // namespace
