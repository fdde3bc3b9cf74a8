#include <gtest/gtest.h>

#include "lvio/relative_pose_factor.hpp"

namespace {

Eigen::Isometry3d make_pose(double yaw, double pitch, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() = t;
  return T;
}

std::vector<double> evaluate(const ceres::CostFunction& f, const Eigen::Isometry3d& Ti, const Eigen::Isometry3d& Tj) {
  Eigen::Quaterniond qi(Ti.rotation()), qj(Tj.rotation());
  Eigen::Vector3d pi = Ti.translation(), pj = Tj.translation();
  const double* params[] = {qi.coeffs().data(), pi.data(), qj.coeffs().data(), pj.data()};
  std::vector<double> r(6);
  EXPECT_TRUE(f.Evaluate(params, r.data(), nullptr));
  return r;
}

TEST(RelativePoseFactor, ZeroAtTheMeasuredMotion) {
  const auto Ti = make_pose(0.3, 0.1, {1, 2, 3});
  const auto Tij = make_pose(-0.2, 0.05, {2.0, -0.5, 0.1});
  const lvio::RelativePoseFactor f(Tij, 0.1, 0.01);
  for (double r : evaluate(f, Ti, Ti * Tij)) EXPECT_NEAR(r, 0.0, 1e-12);
}

TEST(RelativePoseFactor, ResidualScalesWithSigma) {
  const auto Ti = make_pose(0.0, 0.0, {0, 0, 0});
  const auto Tij = make_pose(0.0, 0.0, {1, 0, 0});
  const lvio::RelativePoseFactor f(Tij, 0.5, 0.01);
  // 0.1 m too far along x is 0.2 sigmas; a 0.02 rad yaw error is 2 sigmas on z.
  const auto r = evaluate(f, Ti, make_pose(0.02, 0.0, {1.1, 0, 0}));
  EXPECT_NEAR(r[0], 0.2, 1e-9);
  EXPECT_NEAR(r[5], 2.0, 1e-3);
}

}  // namespace
