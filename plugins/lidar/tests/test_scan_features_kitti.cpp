// extract_features on real KITTI raw drive_0013 sweeps (HDL-64E, 10 Hz, ~120k returns), in the IMU body frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "kitti_scans.hpp"
#include "lvio_test/data.hpp"
#include "scan_features.hpp"

namespace lvio::lidar {
namespace {

const char* const kDrive = "kitti_raw/2011_09_26/2011_09_26_drive_0013_sync";

// Heights, measured on these scans: the road just ahead of the car is at z ≈ −1.69 m in the Velodyne frame (the
// mode of returns 4–8 m ahead; KITTI's sheet says the Velodyne is 1.73 m up), and calib_imu_to_velo puts the IMU
// 0.80 m below the Velodyne, so the road is ≈ 0.89 m below the body (IMU) origin. But drive_0013 runs beside a wide
// grass median and verges about 0.18 m above the road (a curb), and they hold more returns than the road: the
// SAC plane (0.1 m threshold) lands on them or straddles road and verge with a 1–2° tilt; over the first ten scans
// d is 0.71–0.83. So d must lie between the verge (≈ 0.70) and the road (≈ 0.90).
constexpr double kRoadBelowImu = 0.89, kVergeBelowImu = 0.70;

TEST(KittiDrive13Features, GroundPlaneAndPlanarPoints) {
  LVIO_REQUIRE_DATA(kDrive);
  const auto scans = test::load_kitti_scans(lvio::test::data_path(kDrive), 10);
  ASSERT_EQ(scans.clouds.size(), 10u);
  EXPECT_NEAR(scans.T_body_velo.translation().z(), 0.80, 0.01);
  for (std::size_t i = 0; i < scans.clouds.size(); ++i) {
    SCOPED_TRACE("scan " + std::to_string(i));
    const PointCloud& cloud = scans.clouds[i];
    const ScanFeatures f = extract_features(cloud, scans.T_body_velo, 0, nullptr, ScanModel{}, FeatureOptions{});
    EXPECT_TRUE(f.warning.empty()) << f.warning;
    EXPECT_GT(f.input_points, 100000u);
    EXPECT_GT(f.valid_points, 60000u);
    ASSERT_TRUE(f.has_ground_plane);
    // The body (IMU) frame is nearly level on this road: within 3° of its z axis.
    EXPECT_GT(f.ground_plane.z(), std::cos(3 * 3.14159265358979 / 180)) << f.ground_plane.transpose();
    EXPECT_GT(f.ground_plane.w(), kVergeBelowImu - 0.03) << f.ground_plane.transpose();
    EXPECT_LT(f.ground_plane.w(), kRoadBelowImu + 0.03) << f.ground_plane.transpose();
    EXPECT_GT(f.ground_candidates, 10000u);
    EXPECT_GT(f.ground.size(), 300u);
    EXPECT_GT(f.planar_candidates, 5000u);
    EXPECT_GT(f.surface.size(), 500u);
    EXPECT_LT(f.surface.size(), f.planar_candidates);
    for (const auto& p : f.ground) ASSERT_LT(std::abs(f.ground_plane.head<3>().dot(p) + f.ground_plane.w()), 0.1);
    if (i == 0)
      std::printf(
          "scan 0: %zu points, %zu in the image, %zu ground candidates -> %zu ground voxels, %zu planar -> "
          "%zu surface voxels, plane n = (%.4f %.4f %.4f) d = %.4f\n",
          f.input_points, f.valid_points, f.ground_candidates, f.ground.size(), f.planar_candidates, f.surface.size(),
          f.ground_plane.x(), f.ground_plane.y(), f.ground_plane.z(), f.ground_plane.w());
  }
}

TEST(KittiDrive13Features, DeterministicWithDeskew) {
  LVIO_REQUIRE_DATA(kDrive);
  const auto scans = test::load_kitti_scans(lvio::test::data_path(kDrive), 2);
  ASSERT_FALSE(scans.clouds.empty());
  ASSERT_TRUE(scans.clouds[0].has_time);
  // A constant forward motion stands in for the IMU's, so the deskew path runs too.
  const SweepMotion motion = [](double dt) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = 8 * dt;
    return T;
  };
  const ScanFeatures a = extract_features(scans.clouds[0], scans.T_body_velo, 0.01, motion, {}, {});
  const ScanFeatures other = extract_features(scans.clouds[1], scans.T_body_velo, 0.01, motion, {}, {});
  const ScanFeatures b = extract_features(scans.clouds[0], scans.T_body_velo, 0.01, motion, {}, {});
  ASSERT_FALSE(a.ground.empty());
  EXPECT_EQ(a.ground, b.ground);
  EXPECT_EQ(a.surface, b.surface);
  EXPECT_EQ(a.ground_plane, b.ground_plane);
  EXPECT_EQ(a.planar_candidates, b.planar_candidates);
  EXPECT_NE(a.surface, other.surface);
}

}  // namespace
}  // namespace lvio::lidar
