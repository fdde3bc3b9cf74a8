// The factor's analytic Jacobians against central differences in each block's tangent space (Ceres' own Plus for
// the quaternions and the gravity direction), at random states whose biases are off the linearization point so
// the first-order bias correction is exercised.
#include <gtest/gtest.h>

#include <ceres/manifold.h>
#include <ceres/sphere_manifold.h>

#include <random>

#include "imu_preintegration_factor.hpp"

namespace {
using namespace lvio::imu;
using Vec3 = Eigen::Vector3d;

struct Blocks {
  std::vector<std::vector<double>> values;
  std::vector<const double*> pointers() const {
    std::vector<const double*> p;
    for (const auto& v : values) p.push_back(v.data());
    return p;
  }
};

Vec3 random_vec(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> n(0, scale);
  return {n(rng), n(rng), n(rng)};
}

std::vector<double> quat_block(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }
std::vector<double> vec_block(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

std::shared_ptr<Preintegration> random_preintegration(std::mt19937_64& rng) {
  const Vec3 ba = random_vec(rng, 0.1), bg = random_vec(rng, 0.01);
  NoiseDensities noise{0.02, 0.002, 0.001, 1e-4};
  auto pre = std::make_shared<Preintegration>(Vec3(0.3, 0.1, 9.8) + random_vec(rng, 0.5), random_vec(rng, 0.5), ba,
                                              bg, noise);
  for (int k = 0; k < 60; ++k) pre->push(0.005, Vec3(0.3, 0.1, 9.8) + random_vec(rng, 1.0), random_vec(rng, 0.8));
  return pre;
}

TEST(ImuPreintegrationFactor, AnalyticJacobiansMatchNumericInTheTangentSpace) {
  std::mt19937_64 rng(42);
  const ceres::EigenQuaternionManifold quat;
  const ceres::SphereManifold<3> sphere;
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const auto pre = random_preintegration(rng);
    const ImuPreintegrationFactor f(pre, 9.81);
    const auto qi = Eigen::Quaterniond::UnitRandom(), qj = Eigen::Quaterniond::UnitRandom();
    Blocks b;
    b.values = {quat_block(qi),
                vec_block(random_vec(rng, 2)),
                vec_block(random_vec(rng, 1)),
                vec_block(pre->linearized_ba() + random_vec(rng, 0.05)),  // off the linearization point
                vec_block(pre->linearized_bg() + random_vec(rng, 0.02)),
                quat_block(qj),
                vec_block(random_vec(rng, 2)),
                vec_block(random_vec(rng, 1)),
                vec_block(random_vec(rng, 0.1)),
                vec_block(random_vec(rng, 0.01)),
                vec_block(random_vec(rng, 1).normalized())};
    const auto ptrs = b.pointers();
    std::vector<std::vector<double>> jac(11);
    std::vector<double*> jac_ptrs;
    for (int k = 0; k < 11; ++k) {
      jac[k].resize(15 * b.values[k].size());
      jac_ptrs.push_back(jac[k].data());
    }
    Eigen::Matrix<double, 15, 1> r0;
    ASSERT_TRUE(f.Evaluate(ptrs.data(), r0.data(), jac_ptrs.data()));

    for (int k = 0; k < 11; ++k) {
      const int ambient = static_cast<int>(b.values[k].size());
      const ceres::Manifold* m = (k == 0 || k == 5) ? static_cast<const ceres::Manifold*>(&quat)
                                 : k == 10          ? static_cast<const ceres::Manifold*>(&sphere)
                                                    : nullptr;
      const int tangent = m ? m->TangentSize() : ambient;
      // What Ceres uses: the ambient Jacobian times the manifold's PlusJacobian.
      Eigen::Map<Eigen::Matrix<double, 15, Eigen::Dynamic, Eigen::RowMajor>> Ja(jac[k].data(), 15, ambient);
      Eigen::MatrixXd analytic = Ja;
      if (m) {
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> P(ambient, tangent);
        m->PlusJacobian(b.values[k].data(), P.data());
        analytic = Ja * P;
      }
      Eigen::MatrixXd numeric(15, tangent);
      const double h = 1e-6;
      for (int c = 0; c < tangent; ++c) {
        Eigen::Matrix<double, 15, 1> rp, rm;
        for (const double sign : {1.0, -1.0}) {
          Blocks moved = b;
          std::vector<double> delta(tangent, 0.0);
          delta[c] = sign * h;
          if (m) {
            m->Plus(b.values[k].data(), delta.data(), moved.values[k].data());
          } else {
            moved.values[k][c] += delta[c];
          }
          const auto mp = moved.pointers();
          ASSERT_TRUE(f.Evaluate(mp.data(), sign > 0 ? rp.data() : rm.data(), nullptr));
        }
        numeric.col(c) = (rp - rm) / (2 * h);
      }
      const double err = (analytic - numeric).cwiseAbs().maxCoeff();
      const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
      worst = std::max(worst, err / scale);
      EXPECT_LT(err / scale, 1e-6) << "trial " << trial << ", block " << k << "\nanalytic\n"
                                   << analytic << "\nnumeric\n"
                                   << numeric;
    }
  }
  std::printf("[figures] worst relative Jacobian difference %.2e\n", worst);
}

TEST(ImuPreintegrationFactor, ResidualIsZeroOnTheStateThePreintegrationPredicts) {
  std::mt19937_64 rng(3);
  const auto pre = random_preintegration(rng);
  const Vec3 g(0.3, -9.7, 1.2);
  NavState si{Eigen::Quaterniond::UnitRandom(), random_vec(rng, 3), random_vec(rng, 2)};
  const Vec3 ba = pre->linearized_ba() + random_vec(rng, 0.05), bg = pre->linearized_bg() + random_vec(rng, 0.005);
  const NavState sj = pre->predict(si, ba, bg, g);
  const ImuPreintegrationFactor f(pre, g.norm());
  const Vec3 dir = g.normalized();
  const std::vector<std::vector<double>> values = {
      quat_block(si.q), vec_block(si.p), vec_block(si.v), vec_block(ba), vec_block(bg), quat_block(sj.q),
      vec_block(sj.p),  vec_block(sj.v), vec_block(ba),   vec_block(bg), vec_block(dir)};
  std::vector<const double*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.data());
  Eigen::Matrix<double, 15, 1> r;
  ASSERT_TRUE(f.Evaluate(ptrs.data(), r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-6);
  // And a 1 cm position error on j shows up whitened (positive definite information). Samples this random are
  // motion the 200 Hz rule cannot follow as well as noise, so the covariance holds more than the sensor's share.
  std::vector<std::vector<double>> moved = values;
  moved[6][0] += 1e-2;
  std::vector<const double*> mp;
  for (const auto& v : moved) mp.push_back(v.data());
  ASSERT_TRUE(f.Evaluate(mp.data(), r.data(), nullptr));
  EXPECT_GT(r.norm(), 1.0);
}

}  // namespace
