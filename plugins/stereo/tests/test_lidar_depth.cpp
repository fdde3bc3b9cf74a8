// Lidar depth for image features on a ray-cast 64-ring sweep of known scenes: a wall, the road, a depth edge, a
// pole, and a sweep taken while driving. The depth factor's residual and Jacobian.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "depth_prior_factor.hpp"
#include "lidar_depth.hpp"
#include "lvio_test/tangent_jacobians.hpp"

namespace lvio::stereo {
namespace {

// KITTI's rectified left camera, 0.3 m ahead of and 0.1 m below the lidar, which is the body frame (x forward, y
// left, z up).
Camera kitti_camera() {
  CameraIntrinsics k;
  k.width = 1242;
  k.height = 375;
  k.fx = k.fy = 721.5;
  k.cx = 609.6;
  k.cy = 172.9;
  return Camera(k);
}

Eigen::Isometry3d body_camera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera x right, y down, z forward
  T.translation() = Eigen::Vector3d(0.3, 0, -0.1);
  return T;
}

// The scene as the distance along a ray from a point; infinity where the ray hits nothing.
using Scene = std::function<double(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction)>;

double plane_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& n, double offset) {
  const double s = (offset - n.dot(o)) / n.dot(d);
  return s > 0 ? s : INFINITY;
}

// A wall across the road at x = `at`, and the road 1.7 m below the lidar.
Scene wall_and_road(double at) {
  return [at](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    return std::min(plane_hit(o, d, Eigen::Vector3d::UnitX(), at), plane_hit(o, d, Eigen::Vector3d::UnitZ(), -1.7));
  };
}

// An HDL-64-like sweep: 64 rings from -24.8 to +2 degrees, 0.17 degrees apart in azimuth, spinning clockwise and
// facing forward at the sweep's stamp, so a return at azimuth a is measured -a / 2 pi of 0.1 s after it. The body
// drives along x at `speed` meanwhile.
PointCloud sweep(const Scene& scene, double speed = 0) {
  PointCloud c;
  c.has_time = true;
  for (int ring = 0; ring < 64; ++ring) {
    const double e = (-24.8 + 26.8 * ring / 63.0) * M_PI / 180;
    for (double a_deg = -60; a_deg <= 60; a_deg += 0.17) {
      const double a = a_deg * M_PI / 180, t = -a / (2 * M_PI) * 0.1;
      const Eigen::Vector3d origin(speed * t, 0, 0);
      const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      const double s = scene(origin, d);
      if (!std::isfinite(s) || s > 120) continue;
      const Eigen::Vector3d p = s * d;  // in the lidar's frame at the return's time
      LidarPoint lp;
      lp.x = static_cast<float>(p.x());
      lp.y = static_cast<float>(p.y());
      lp.z = static_cast<float>(p.z());
      lp.time_offset = static_cast<float>(t);
      c.points.push_back(lp);
    }
  }
  return c;
}

struct Rig {
  Camera camera = kitti_camera();
  Eigen::Isometry3d T_body_camera = body_camera();
  SweepBuffer buffer{camera, T_body_camera, Eigen::Isometry3d::Identity()};
  SweepDepth depth_of(
      const PointCloud& cloud,
      const SweepDepth::Motion& motion = [](double) { return Eigen::Isometry3d::Identity(); }) {
    buffer.add(0, cloud);
    return SweepDepth(*buffer.nearest(0, 0.1), 0.0, motion, camera, T_body_camera);
  }
  // The true depth along the pixel's ray in a scene seen from the camera at the sweep's stamp.
  double truth(const Scene& scene, const Eigen::Vector2d& pixel) const {
    const Eigen::Vector3d ray(camera.unproject(pixel).x(), camera.unproject(pixel).y(), 1.0);
    return scene(T_body_camera.translation(), T_body_camera.linear() * ray);  // z = 1 along the ray: s is the depth
  }
};

TEST(LidarDepth, MeetsAWallAndTheRoadWhereTheTruthIs) {
  Rig rig;
  const Scene scene = wall_and_road(20);
  const SweepDepth d = rig.depth_of(sweep(scene));
  ASSERT_GT(d.returns(), 5000u);
  for (const Eigen::Vector2d& px :
       {Eigen::Vector2d(700, 150), Eigen::Vector2d(300, 155), Eigen::Vector2d(900, 300), Eigen::Vector2d(620, 200)}) {
    const auto s = d.at(px, rig.camera.unproject(px));
    ASSERT_TRUE(s) << px.transpose();
    const double z = rig.truth(scene, px);
    EXPECT_NEAR(s->depth, z, 1e-3 * z) << px.transpose();
    EXPECT_GE(s->sigma, 0.02 - 1e-9);
    // Facing the wall, the range noise is the depth noise; on the road ahead the ray grazes the plane.
    if (z > 19) {
      EXPECT_NEAR(s->sigma, 0.02, 0.002) << px.transpose();
    }
  }
  // The road 12 m ahead is seen at 8 degrees: its depth is several times less certain than a return's range.
  const Eigen::Vector2d road(620, 275);
  const auto s = d.at(road, rig.camera.unproject(road));
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->depth, rig.truth(scene, road), 0.01);
  EXPECT_GT(s->sigma, 0.1);
}

TEST(LidarDepth, AtADepthEdgeTakesTheForegroundOrNothing) {
  Rig rig;
  // A box 10 m ahead covers the left half of the view (y > 0) in front of a wall at 20 m.
  const Scene scene = [](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    const double near = plane_hit(o, d, Eigen::Vector3d::UnitX(), 10);
    const bool on_box = std::isfinite(near) && (o + near * d).y() > 0;
    return std::min(on_box ? near : INFINITY, wall_and_road(20)(o, d));
  };
  const SweepDepth d = rig.depth_of(sweep(scene));
  int foreground = 0;
  for (double u = 560; u <= 660; u += 1) {  // across the box's edge, which the camera sees at u = 610
    const Eigen::Vector2d px(u, 150);
    const auto s = d.at(px, rig.camera.unproject(px));
    if (!s) continue;
    const bool near = std::abs(s->depth - 9.7) < 0.01, far = std::abs(s->depth - 19.7) < 0.02;
    EXPECT_TRUE(near || far) << "u " << u << ": depth " << s->depth;
    foreground += near;
  }
  EXPECT_GT(foreground, 40);
}

TEST(LidarDepth, TakesTheSurfaceTheStereoMatchSaw) {
  Rig rig;
  // A pole 8 m ahead, 0.3 m wide, in front of the wall at 20 m.
  const Scene scene = [](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    const double near = plane_hit(o, d, Eigen::Vector3d::UnitX(), 8);
    const bool on_pole = std::isfinite(near) && std::abs((o + near * d).y() - 0.5) < 0.15;
    return std::min(on_pole ? near : INFINITY, wall_and_road(20)(o, d));
  };
  const SweepDepth d = rig.depth_of(sweep(scene));
  const double fb = 721.5 * 0.54;
  // Just beside the pole (which the camera sees at u = 549-577), the wall, whose returns surround the feature.
  const Eigen::Vector2d beside(580, 150);
  const auto wall = d.at_stereo(beside, rig.camera.unproject(beside), 19.5, fb);
  ASSERT_TRUE(wall);
  EXPECT_NEAR(wall->depth, 19.7, 0.01);
  EXPECT_FALSE(d.at_stereo(beside, rig.camera.unproject(beside), 7.6, fb));   // the pole's are all on one side
  EXPECT_FALSE(d.at_stereo(beside, rig.camera.unproject(beside), 12.0, fb));  // nothing within a pixel of 12 m
  // On the pole.
  const Eigen::Vector2d on(563, 150);
  const auto pole = d.at_stereo(on, rig.camera.unproject(on), 7.65, fb);
  ASSERT_TRUE(pole);
  EXPECT_NEAR(pole->depth, 7.7, 0.01);
}

TEST(LidarDepth, NeedsReturnsAboveAndBelow) {
  Rig rig;
  const SweepDepth d = rig.depth_of(sweep(wall_and_road(20)));
  // The top ring is 2 degrees up, about 25 px above the horizon's row: nothing above it to interpolate from.
  const Eigen::Vector2d sky(600, 20);
  EXPECT_FALSE(d.at(sky, rig.camera.unproject(sky)));
}

TEST(LidarDepth, UndoesTheMotionDuringTheSweep) {
  Rig rig;
  const Scene scene = wall_and_road(20);
  const double speed = 15;  // m/s: each return is up to 17 cm from where it would be at the exposure
  const PointCloud cloud = sweep(scene, speed);
  const SweepDepth moved = rig.depth_of(cloud, [speed](double dt) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = speed * dt;
    return T;
  });
  const SweepDepth still = rig.depth_of(cloud);
  const Eigen::Vector2d edge(100, 150);  // 35 degrees left: measured 10 ms before the exposure
  const auto a = moved.at(edge, rig.camera.unproject(edge)), b = still.at(edge, rig.camera.unproject(edge));
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->depth, rig.truth(scene, edge), 0.005);
  EXPECT_GT(std::abs(b->depth - rig.truth(scene, edge)), 0.1);
}

TEST(InverseDepthPriorFactor, IsTheDepthsSigmaInInverseDepth) {
  const InverseDepthPriorFactor f(20.0, 0.2);
  EXPECT_DOUBLE_EQ(f.inverse_depth(), 0.05);
  EXPECT_DOUBLE_EQ(f.sigma(), 0.2 / 400);
  double rho = 1 / 20.2, r = 0;
  const double* blocks[] = {&rho};
  ASSERT_TRUE(f.Evaluate(blocks, &r, nullptr));
  // 20 cm deeper is about one sigma.
  EXPECT_NEAR(r, -1.0, 0.02);
  lvio::test::expect_tangent_jacobians_match(f, {{1 / 25.0}}, {false});
}

}  // namespace
}  // namespace lvio::stereo
