// The analytic Jacobians of the visual factors against central differences taken in the tangent space of each
// block (Ceres' EigenQuaternionManifold for rotations), which is the space the solver actually steps in.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>

#include "lvio_test/tangent_jacobians.hpp"
#include "reprojection_factor.hpp"

namespace lvio::stereo {
namespace {

Eigen::Isometry3d pose(const Eigen::Vector3d& rotvec, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(rotvec.norm(), rotvec.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

using lvio::test::expect_tangent_jacobians_match;
using lvio::test::quat_block;
using lvio::test::vec_block;

const PinholeK kKitti{718.856, 718.856, 607.19, 185.22};

TEST(ReprojectionFactor, ZeroResidualAtTheTruePoint) {
  const Eigen::Isometry3d T_bc = pose({-1.2, 1.2, -1.2}, {0.3, -0.1, 0.8});
  const Eigen::Isometry3d T_wh = pose({0.05, -0.1, 0.2}, {1, 2, 0.5});
  const Eigen::Isometry3d T_wt = pose({0.02, 0.08, 0.25}, {2.5, 2.1, 0.45});
  const Eigen::Vector3d bearing(0.1, -0.05, 1.0);
  const double rho = 1.0 / 12.0;
  const Eigen::Vector3d P_t = (T_wt * T_bc).inverse() * (T_wh * T_bc * (bearing / rho));
  const Eigen::Vector2d u(kKitti.fx * P_t.x() / P_t.z() + kKitti.cx, kKitti.fy * P_t.y() / P_t.z() + kKitti.cy);
  ReprojectionFactor f(bearing, u, kKitti, T_bc, T_bc, 1.0);
  auto qh = quat_block(T_wh), ph = vec_block(T_wh.translation()), qt = quat_block(T_wt),
       pt = vec_block(T_wt.translation());
  const double* blocks[] = {qh.data(), ph.data(), qt.data(), pt.data(), &rho};
  double r[2];
  ASSERT_TRUE(f.Evaluate(blocks, r, nullptr));
  EXPECT_NEAR(r[0], 0, 1e-9);
  EXPECT_NEAR(r[1], 0, 1e-9);
  // One pixel off with sigma 0.5 px is a residual of 2.
  ReprojectionFactor g(bearing, u + Eigen::Vector2d(1, 0), kKitti, T_bc, T_bc, 0.5);
  ASSERT_TRUE(g.Evaluate(blocks, r, nullptr));
  EXPECT_NEAR(r[0], -2, 1e-9);
}

TEST(ReprojectionFactor, AnalyticJacobiansMatchNumericInTheTangentSpace) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T_bc = pose({-1.2 + 0.1 * u(rng), 1.2, -1.2}, {0.3 * u(rng), -0.1, 0.8});
    const Eigen::Isometry3d T_bt = T_bc * pose({0.01 * u(rng), 0.0, 0.005}, {0.54, 0.01 * u(rng), 0});  // right cam
    const Eigen::Isometry3d T_wh = pose({0.3 * u(rng), 0.3 * u(rng), 2 * u(rng)}, {u(rng), u(rng), u(rng)});
    const Eigen::Isometry3d T_wt = T_wh * pose({0.05 * u(rng), 0.05 * u(rng), 0.1 * u(rng)}, {0.2 * u(rng), 0.1 * u(rng), 1.0});
    const Eigen::Vector3d bearing(0.3 * u(rng), 0.2 * u(rng), 1.0);
    const Eigen::Vector2d measured(600 + 50 * u(rng), 180 + 30 * u(rng));
    const double rho = 1.0 / (5 + 20 * (u(rng) + 1));
    ReprojectionFactor f(bearing, measured, kKitti, T_bc, trial % 2 ? T_bt : T_bc, 0.7);
    expect_tangent_jacobians_match(f,
                                   {quat_block(T_wh), vec_block(T_wh.translation()), quat_block(T_wt),
                                    vec_block(T_wt.translation()), {rho}},
                                   {true, false, true, false, false});
  }
}

TEST(HostStereoFactor, ConstrainsDepthAndMatchesNumericJacobian) {
  const Eigen::Isometry3d T_rl = pose({0.002, -0.001, 0.003}, {-0.54, 0.002, 0.001});
  const Eigen::Vector3d bearing(0.2, -0.1, 1.0);
  const double depth = 15;
  const Eigen::Vector3d P = T_rl * (bearing * depth);
  const Eigen::Vector2d u(kKitti.fx * P.x() / P.z() + kKitti.cx, kKitti.fy * P.y() / P.z() + kKitti.cy);
  HostStereoFactor f(bearing, u, kKitti, T_rl, 1.0);
  double rho = 1 / depth, r[2];
  const double* blocks[] = {&rho};
  ASSERT_TRUE(f.Evaluate(blocks, r, nullptr));
  EXPECT_NEAR(std::hypot(r[0], r[1]), 0, 1e-9);
  // 10 % deeper moves the right projection by about 0.1 * 718.9 * 0.54 / 15 ≈ 2.3 px of disparity (inverse).
  double rho_far = 1 / (depth * 1.1);
  const double* far_blocks[] = {&rho_far};
  ASSERT_TRUE(f.Evaluate(far_blocks, r, nullptr));
  EXPECT_NEAR(std::abs(r[0]), kKitti.fx * 0.54 / 15 * (1 - 1 / 1.1), 0.2);
  expect_tangent_jacobians_match(f, {{1 / 8.0}}, {false});
}

// A match off its epipolar line (KITTI's right half is misaligned by up to 0.6 px) from a start 20 % too deep: the
// fit lands where the factor's gradient vanishes, which a midpoint triangulation only approximates.
TEST(HostStereoFactor, BestFitInverseDepthMinimizesTheFactor) {
  const Eigen::Isometry3d T_rl = pose({0.002, -0.001, 0.003}, {-0.54, 0.002, 0.001});
  const Eigen::Vector3d bearing(0.3, -0.1, 1.0);
  const Eigen::Vector3d P = T_rl * (bearing * 25.0);
  const Eigen::Vector2d u(kKitti.fx * P.x() / P.z() + kKitti.cx + 0.4, kKitti.fy * P.y() / P.z() + kKitti.cy + 0.6);
  const HostStereoFactor f(bearing, u, kKitti, T_rl, 1.0);
  auto cost_and_gradient = [&](double rho) {
    double r[2], j[2];
    double* jacobians[] = {j};
    const double* blocks[] = {&rho};
    EXPECT_TRUE(f.Evaluate(blocks, r, jacobians));
    return std::make_pair(0.5 * (r[0] * r[0] + r[1] * r[1]), j[0] * r[0] + j[1] * r[1]);
  };
  const double start = 1 / 30.0;
  const double rho = best_fit_inverse_depth(f, start);
  const auto [cost, gradient] = cost_and_gradient(rho);
  EXPECT_GT(cost_and_gradient(start).first, cost + 1);
  EXPECT_NEAR(gradient, 0, 1e-9);
  EXPECT_LT(cost, cost_and_gradient(rho * (1 + 1e-4)).first);
  EXPECT_LT(cost, cost_and_gradient(rho * (1 - 1e-4)).first);
  // What is left is the vertical offset, which no depth explains.
  EXPECT_NEAR(std::sqrt(2 * cost), 0.6, 0.05);
}

TEST(ReprojectionFactor, RejectsPointsBehindTheCamera) {
  ReprojectionFactor f({0, 0, 1}, {600, 180}, kKitti, Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(), 1);
  const double q[4] = {0, 0, 0, 1}, p[3] = {0, 0, 0}, qt[4] = {0, 1, 0, 0}, pt[3] = {0, 0, 0}, rho = 0.1;
  const double* blocks[] = {q, p, qt, pt, &rho};  // target turned half a turn about y: the point is behind it
  double r[2];
  EXPECT_FALSE(f.Evaluate(blocks, r, nullptr));
}

}  // namespace
}  // namespace lvio::stereo
