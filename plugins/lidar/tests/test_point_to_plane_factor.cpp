// The point-to-plane factor: its value is the point's signed distance to the map keyframe's plane over σ, and its
// analytic Jacobians match central differences in the solver's tangent space.
#include <gtest/gtest.h>

#include <random>

#include "lvio_test/tangent_jacobians.hpp"
#include "point_to_plane_factor.hpp"

namespace lvio::lidar {
namespace {

using lvio::test::quat_block;
using lvio::test::vec_block;

Eigen::Isometry3d random_pose(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w(n(rng), n(rng), n(rng));
  T.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  T.translation() = 5 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  return T;
}

double evaluate(const PointToPlaneFactor& f, const Eigen::Isometry3d& T_scan, const Eigen::Isometry3d& T_map) {
  const auto qs = quat_block(T_scan), ps = vec_block(T_scan.translation()), qm = quat_block(T_map),
             pm = vec_block(T_map.translation());
  const double* blocks[] = {qs.data(), ps.data(), qm.data(), pm.data()};
  double r = 0;
  EXPECT_TRUE(f.Evaluate(blocks, &r, nullptr));
  return r;
}

TEST(PointToPlaneFactor, IsTheSignedDistanceToTheMapPlaneOverSigma) {
  std::mt19937 rng(3);
  const Eigen::Isometry3d T_scan = random_pose(rng), T_map = random_pose(rng);
  const Plane plane{Eigen::Vector3d(1, 2, 2).normalized(), -4.0};  // in the map keyframe's frame
  // A point on the plane, seen from the scan keyframe, then moved 0.3 m along the normal.
  const Eigen::Vector3d on_plane_map = 4 * plane.normal + Eigen::Vector3d(2, -1, 0) * 0.7;  // (2,-1,0) ⊥ n
  ASSERT_NEAR(plane.distance(on_plane_map), 0, 1e-12);
  const Eigen::Vector3d off_plane_map = on_plane_map + 0.3 * plane.normal;
  const Eigen::Vector3d in_scan = T_scan.inverse() * T_map * off_plane_map;
  EXPECT_NEAR(evaluate(PointToPlaneFactor(in_scan, plane, 0.05), T_scan, T_map), 0.3 / 0.05, 1e-9);
  const Eigen::Vector3d on_in_scan = T_scan.inverse() * T_map * on_plane_map;
  EXPECT_NEAR(evaluate(PointToPlaneFactor(on_in_scan, plane, 0.05), T_scan, T_map), 0, 1e-9);
  // Moving both keyframes together changes nothing: the factor is relative.
  const Eigen::Isometry3d shift = random_pose(rng);
  EXPECT_NEAR(evaluate(PointToPlaneFactor(in_scan, plane, 0.05), shift * T_scan, shift * T_map), 6.0, 1e-9);
}

TEST(PointToPlaneFactor, AnalyticJacobiansMatchNumericInTheTangentSpace) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T_scan = random_pose(rng), T_map = random_pose(rng);
    const Plane plane{Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized(), 3 * n(rng)};
    const PointToPlaneFactor f(10 * Eigen::Vector3d(n(rng), n(rng), n(rng)), plane, 0.05);
    lvio::test::expect_tangent_jacobians_match(
        f, {quat_block(T_scan), vec_block(T_scan.translation()), quat_block(T_map), vec_block(T_map.translation())},
        {true, false, true, false});
  }
}

}  // namespace
}  // namespace lvio::lidar
