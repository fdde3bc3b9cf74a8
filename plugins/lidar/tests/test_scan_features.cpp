// extract_features on ray-cast scans of a known scene: ground, planes, a box edge, a tilted lidar, deskew, and
// clouds with nothing to find.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "deskew.hpp"
#include "scan_features.hpp"
#include "synthetic_scene.hpp"

namespace lvio::lidar {
namespace {

using test::Scene;

Eigen::Isometry3d pose(const Eigen::Vector3d& t, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

// Features of the scene seen by a lidar fixed at T_body_sensor in the body frame.
ScanFeatures features_of(const Scene& scene, const Eigen::Isometry3d& T_body_sensor, const FeatureOptions& o = {}) {
  const ScanModel model;
  const PointCloud cloud = test::render(scene, model, test::fixed(T_body_sensor));
  return extract_features(cloud, T_body_sensor, 0.0, nullptr, model, o);
}

void expect_level_ground(const ScanFeatures& f, double ground_z) {
  ASSERT_TRUE(f.has_ground_plane) << f.warning;
  ASSERT_FALSE(f.ground.empty());
  EXPECT_GT(f.ground_plane.z(), std::cos(0.5 * test::kPi / 180));
  EXPECT_NEAR(f.ground_plane.head<3>().norm(), 1.0, 1e-9);
  EXPECT_NEAR(f.ground_plane.w(), -ground_z, 0.01);
  // The wall's foot is within sac_distance of the road, so a few voxels there are ground too (the SAC's rule):
  // all within that distance, nearly all on the road.
  std::size_t on_road = 0;
  for (const auto& p : f.ground) {
    ASSERT_NEAR(p.z(), ground_z, FeatureOptions{}.sac_distance) << p.transpose();
    on_road += std::abs(p.z() - ground_z) < 0.005;
  }
  EXPECT_GT(on_road, f.ground.size() * 9 / 10);
}

std::size_t near_wall(const std::vector<Eigen::Vector3d>& points, double x, double tolerance) {
  std::size_t n = 0;
  for (const auto& p : points) n += std::abs(p.x() - x) < tolerance;
  return n;
}

TEST(ScanFeatures, FindsTheGroundAndTheWall) {
  const Scene scene;
  const ScanFeatures f = features_of(scene, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(f.warning.empty()) << f.warning;
  expect_level_ground(f, scene.ground_z);
  EXPECT_GT(f.ground_candidates, 10000u);
  EXPECT_GT(f.valid_points, 50000u);
  // The wall's returns are planar and survive the voxel grid as points on the wall.
  EXPECT_GT(near_wall(f.surface, scene.wall_x, 0.01), 100u);
  EXPECT_GT(f.planar_candidates, 5000u);
  std::size_t on_ground = 0;
  for (const auto& p : f.surface) on_ground += p.z() < scene.ground_z + 0.02;
  EXPECT_LT(on_ground, f.surface.size() / 50) << "ground left in the plane set";
}

TEST(ScanFeatures, BoxEdgeIsNotPlanarUnderAStrictThreshold) {
  // Under the paper's threshold (c < 1) a 90° edge 7 m away counts as planar (test_curvature says why); with a
  // threshold a few times above a flat wall's curvature the edge's returns must go while the walls stay.
  const Scene scene;
  FeatureOptions o;
  o.planar_threshold = 0.002;
  o.surface_voxel = 0;  // every planar return, so none can hide in a voxel centroid
  const ScanFeatures f = features_of(scene, Eigen::Isometry3d::Identity(), o);
  const Eigen::Vector2d edge = scene.box_edge();
  std::size_t on_edge = 0, on_box = 0;
  for (const auto& p : f.surface) {
    const double d = (p.head<2>() - edge).norm();
    on_edge += d < 0.03;
    on_box += d > 0.3 && d < 2.0;
  }
  EXPECT_EQ(on_edge, 0u);
  EXPECT_GT(on_box, 200u);  // the box's two faces away from the edge
  EXPECT_GT(near_wall(f.surface, scene.wall_x, 0.001), 1000u);

  // The paper's threshold keeps the edge: documents how permissive c < 1 with a = 10 is.
  o.planar_threshold = FeatureOptions{}.planar_threshold;
  const ScanFeatures paper = features_of(scene, Eigen::Isometry3d::Identity(), o);
  on_edge = 0;
  for (const auto& p : paper.surface) on_edge += (p.head<2>() - edge).norm() < 0.03;
  EXPECT_GT(on_edge, 0u);
}

TEST(ScanFeatures, OcclusionEdgesAreNotPlanar) {
  // The box 5 m in front of the wall: at its silhouette the range jumps from ~7 m to ~12 m between neighbouring
  // columns, and no return whose window spans that jump may be planar.
  Scene scene;
  scene.ground = false;  // nothing but the box and the wall, so every neighbour across the silhouette is the wall
  scene.box_centre = {7, 0};
  FeatureOptions o;
  o.surface_voxel = 0;
  const ScanFeatures f = features_of(scene, Eigen::Isometry3d::Identity(), o);
  // The box's silhouette, seen from the origin: its corners at ±y.
  for (const double sy : {-1.0, 1.0}) {
    const Eigen::Vector2d corner = scene.box_centre + Eigen::Vector2d(0, sy * std::sqrt(2.0) * scene.box_half);
    for (const auto& p : f.surface) ASSERT_GT((p.head<2>() - corner).norm(), 0.05) << p.transpose();
  }
}

class TiltedLidar : public ::testing::TestWithParam<Eigen::Vector3d> {};

TEST_P(TiltedLidar, StillFindsTheGround) {
  // Pitched or rolled by 25°, like KAIST's VLP-16s: beams in one sensor row hit the road at many heights, but
  // adjacent beams on the road are still level in the body frame.
  const Eigen::Vector3d rpy = GetParam() * test::kPi / 180;
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Scene scene;
  const ScanModel model;
  const Eigen::Isometry3d T_body_sensor = pose({0.3, 0, 0.1}, R);
  const PointCloud cloud = test::render(scene, model, test::fixed(T_body_sensor));
  const ScanFeatures f = extract_features(cloud, T_body_sensor, 0.0, nullptr, model, {});
  expect_level_ground(f, scene.ground_z);
  EXPECT_GT(f.ground.size(), 50u);
  EXPECT_FALSE(f.surface.empty());
  // Most road returns must be candidates, not only those where the tilt happens to lie across the beam: taken in
  // the sensor frame, the road's slope along a column is atan(tan 25° · |cos φ|) at azimuth φ from the tilt, under
  // 10° only within ±22° of the tilt axis: a sensor-frame slope keeps a third of the road here (19k of 56k).
  std::size_t road = 0;
  for (const LidarPoint& p : cloud.points) {
    const Eigen::Vector3d b = T_body_sensor * Eigen::Vector3d(p.x, p.y, p.z);
    const double r = Eigen::Vector3d(p.x, p.y, p.z).norm();
    road += std::abs(b.z() - scene.ground_z) < 1e-3 && r >= model.min_range && r <= model.max_range &&
            p.ring < FeatureOptions{}.ground_rows;
  }
  EXPECT_GT(f.ground_candidates, road * 9 / 10) << road << " returns on the road";
}

INSTANTIATE_TEST_SUITE_P(PitchAndRoll, TiltedLidar,
                         ::testing::Values(Eigen::Vector3d(0, 25, 0), Eigen::Vector3d(0, -25, 0),
                                           Eigen::Vector3d(25, 0, 0), Eigen::Vector3d(20, 20, 30)));

TEST(ScanFeatures, WallOnlyHasNoGround) {
  Scene scene;
  scene.ground = scene.box = false;
  const ScanFeatures f = features_of(scene, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(f.has_ground_plane);
  EXPECT_TRUE(f.ground.empty());
  EXPECT_NE(f.warning.find("no ground"), std::string::npos) << f.warning;
  EXPECT_FALSE(f.surface.empty());
}

TEST(ScanFeatures, ARoofAboveTheLidarIsNotGround) {
  // A level ceiling 2 m above the lidar and no floor: level pairs, but above the sensor.
  Scene scene;
  scene.ground = scene.box = scene.wall = false;
  ScanModel model;
  model.bottom_angle_deg = 5;  // upward beams only
  PointCloud cloud;
  cloud.has_ring = true;
  for (int row = 0; row < model.rows; ++row)
    for (int col = 0; col < model.columns; col += 3) {
      const double e = (model.bottom_angle_deg + row * model.vertical_resolution_deg) * test::kPi / 180;
      const double a = -test::kPi + (col + 0.5) * 2 * test::kPi / model.columns;
      const double s = 2.0 / std::sin(e);
      LidarPoint p;
      p.x = static_cast<float>(s * std::cos(e) * std::cos(a));
      p.y = static_cast<float>(s * std::cos(e) * std::sin(a));
      p.z = 2.f;
      p.ring = static_cast<std::int16_t>(row);
      cloud.points.push_back(p);
    }
  const ScanFeatures f = extract_features(cloud, Eigen::Isometry3d::Identity(), 0, nullptr, model, {});
  EXPECT_EQ(f.ground_candidates, 0u);
  EXPECT_FALSE(f.has_ground_plane);
  EXPECT_NE(f.warning.find("no ground"), std::string::npos);
}

TEST(ScanFeatures, NothingToFindIsNotAnError) {
  const ScanModel model;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  PointCloud empty;
  PointCloud nan;
  nan.has_time = nan.has_ring = true;
  const float q = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < 1000; ++i) nan.points.push_back({q, q, q, 0, q, 3});
  nan.points.push_back({inf, 1, 1, 0, 0, 3});
  PointCloud bad_rings;  // rings the model does not have, and returns outside the range window
  bad_rings.has_ring = true;
  bad_rings.points.push_back({10, 0, -1, 0, 0, 64});
  bad_rings.points.push_back({10, 0, -1, 0, 0, -1});
  bad_rings.points.push_back({10, 0, -1, 0, 0, 32767});
  bad_rings.points.push_back({1, 0, 0, 0, 0, 5});
  bad_rings.points.push_back({100, 0, 0, 0, 0, 5});
  Scene nothing;
  nothing.ground = nothing.wall = nothing.box = false;
  const PointCloud sky = test::render(nothing, model, test::fixed(I));
  for (const PointCloud* cloud : std::vector<const PointCloud*>{&empty, &nan, &bad_rings, &sky}) {
    const ScanFeatures f = extract_features(*cloud, I, 0.0, nullptr, model, {});
    EXPECT_EQ(f.valid_points, 0u);
    EXPECT_TRUE(f.ground.empty());
    EXPECT_TRUE(f.surface.empty());
    EXPECT_FALSE(f.has_ground_plane);
    EXPECT_NE(f.warning.find("no ground"), std::string::npos) << f.warning;
    EXPECT_NE(f.warning.find("no planar"), std::string::npos) << f.warning;
  }
  EXPECT_EQ(extract_features(nan, I, 0.0, nullptr, model, {}).input_points, 1001u);
}

TEST(ScanFeatures, BadParametersAreAWarning) {
  const Scene scene;
  const ScanModel good;
  const PointCloud cloud = test::render(scene, good, test::fixed(Eigen::Isometry3d::Identity()));
  ScanModel model;
  model.columns = 0;
  FeatureOptions o;
  EXPECT_FALSE(extract_features(cloud, Eigen::Isometry3d::Identity(), 0, nullptr, model, o).warning.empty());
  o.curvature_n = 0;
  EXPECT_FALSE(extract_features(cloud, Eigen::Isometry3d::Identity(), 0, nullptr, good, o).warning.empty());
}

TEST(ScanFeatures, WithoutRingOrTimeRowsComeFromElevation) {
  const Scene scene;
  const ScanModel model;
  PointCloud cloud = test::render(scene, model, test::fixed(Eigen::Isometry3d::Identity()));
  const ScanFeatures with_ring = extract_features(cloud, Eigen::Isometry3d::Identity(), 0, nullptr, model, {});
  cloud.has_ring = cloud.has_time = false;
  const ScanFeatures from_elevation = extract_features(cloud, Eigen::Isometry3d::Identity(), 0, nullptr, model, {});
  expect_level_ground(from_elevation, scene.ground_z);
  // The rays are cast at the row centres, so elevation binning recovers the same rows.
  EXPECT_EQ(from_elevation.valid_points, with_ring.valid_points);
  EXPECT_EQ(from_elevation.surface, with_ring.surface);
}

// Body moving forward at 10 m/s during the 0.1 s sweep; the cloud is stamped mid-sweep, the reference time is
// the sweep's start (scan_offset = 0.05 s), so returns are taken up to 1 m ahead of the reference pose.
TEST(ScanFeatures, DeskewPutsReturnsWhereTheyAre) {
  Scene scene;
  scene.wall_x = 15;
  scene.box = false;
  const ScanModel model;
  const Eigen::Isometry3d T_body_sensor = pose({0.5, 0, 0.8});
  const SweepMotion motion = [](double dt) { return pose({10 * dt, 0, 0}); };
  const PointCloud cloud = test::render(
      scene, model, [&](double t) { return motion(t) * T_body_sensor; }, 0.05);
  FeatureOptions o;
  o.surface_voxel = o.ground_voxel = 0;
  const ScanFeatures f = extract_features(cloud, T_body_sensor, 0.05, motion, model, o);
  ASSERT_TRUE(f.has_ground_plane) << f.warning;
  EXPECT_NEAR(f.ground_plane.w(), -scene.ground_z, 1e-3);
  double worst = 0;
  std::size_t wall = 0;
  for (const auto& p : f.surface)
    if (p.x() > 10) {
      worst = std::max(worst, std::abs(p.x() - scene.wall_x));
      ++wall;
    }
  EXPECT_GT(wall, 1000u);
  EXPECT_LT(worst, 1e-3);
  for (const auto& p : f.ground) {
    if (p.x() < scene.wall_x - 1) {  // away from the wall's foot
      ASSERT_NEAR(p.z(), scene.ground_z, 1e-3);
    }
  }

  // Not deskewed, the wall is smeared over the half metre the body moved while the lidar swept across it.
  const ScanFeatures raw = extract_features(cloud, T_body_sensor, 0.05, nullptr, model, o);
  double smear = 0;
  for (const auto& p : raw.surface)
    if (p.x() > 10) smear = std::max(smear, std::abs(p.x() - scene.wall_x));
  EXPECT_GT(smear, 0.3);
}

TEST(Deskewer, InterpolatesARotatingMotionToMicrometres) {
  const Eigen::Isometry3d T_body_sensor =
      pose({0.2, -0.1, 1.0}, Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix());
  const SweepMotion motion = [](double dt) {
    return pose({8 * dt, 1 * dt * dt, 0}, Eigen::AngleAxisd(1.0 * dt, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  };
  const Deskewer deskew(motion, T_body_sensor, -0.05, 0.05);
  const Eigen::Vector3f p(30.f, -4.f, 2.f);
  for (double t = -0.06; t <= 0.06; t += 0.00037) {
    const double tc = std::clamp(t, -0.05, 0.05);  // beyond the span it holds the end pose
    const Eigen::Vector3d exact = motion(tc) * T_body_sensor * p.cast<double>();
    ASSERT_LT((deskew.apply(p, t).cast<double>() - exact).norm(), 1e-5) << t;
  }
}

TEST(ScanFeatures, IsDeterministic) {
  const Scene scene;
  const ScanModel model;
  const Eigen::Isometry3d T = pose({0.3, 0, 0.1}, Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix());
  const PointCloud cloud = test::render(scene, model, test::fixed(T));
  const ScanFeatures a = extract_features(cloud, T, 0, nullptr, model, {});
  const ScanFeatures b = extract_features(cloud, T, 0, nullptr, model, {});
  EXPECT_EQ(a.ground, b.ground);
  EXPECT_EQ(a.surface, b.surface);
  EXPECT_EQ(a.ground_plane, b.ground_plane);
  EXPECT_EQ(a.planar_candidates, b.planar_candidates);
}

}  // namespace
}  // namespace lvio::lidar
