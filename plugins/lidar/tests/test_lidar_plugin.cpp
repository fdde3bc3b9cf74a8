// The lidar plugin under the test harness (a real factor graph, solves after each keyframe as in deterministic
// mode): alone it makes keyframes and follows a simulated motion; with another plugin's keyframes it attaches the
// scan centred on each one, whichever comes first; bad scans warn and never stop it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lidar_plugin.hpp"
#include "lvio_test/plugin_harness.hpp"
#include "synthetic_scene.hpp"

namespace lvio::lidar {
namespace {

using Harness = lvio::test::PluginHarness<LidarPlugin>;

constexpr double kSpeed = 5.0;  // m/s along x
constexpr Timestamp kPeriod = 100'000'000;

Calibration calibration(const Eigen::Isometry3d& T_body_lidar = Eigen::Isometry3d::Identity()) {
  Calibration c;
  c.body_frame = "body";
  c.channels["lidar"].T_body_sensor = T_body_lidar;
  return c;
}

// The scan whose mid-sweep stamp is k periods after the start, of the test scene, while driving along x.
Measurement scan(int k, const test::Scene& scene = {},
                 const Eigen::Isometry3d& T_body_lidar = Eigen::Isometry3d::Identity()) {
  const double mid = 0.1 * k;
  const test::SensorPose pose = [mid, T_body_lidar](double t) {  // t: seconds since this sweep started
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = kSpeed * (mid + t - 0.05);
    return T * T_body_lidar;
  };
  return Measurement{k * kPeriod, "lidar", test::render(scene, ScanModel{}, pose)};
}

std::int64_t counter(const Harness& h, const std::string& name) {
  const auto c = const_cast<Harness&>(h).diagnostics().counters();
  const auto it = c.find(name);
  return it == c.end() ? 0 : it->second;
}

TEST(LidarPlugin, AloneItMakesKeyframesAndFollowsTheMotion) {
  Harness h(calibration(), {}, "lidar");
  h.configure("{create_keyframes: always, keyframe_interval: 0.2, report_frames: true}");
  for (int k = 0; k < 8; ++k) h.feed(scan(k));
  ASSERT_EQ(h.frame_poses.size(), 8u);
  double worst = 0;
  for (const auto& [stamp, T] : h.frame_poses) {
    const Eigen::Vector3d truth(kSpeed * to_seconds(stamp), 0, 0);
    worst = std::max(worst, (T.translation() - truth).norm());
    EXPECT_LT(Eigen::AngleAxisd(T.rotation()).angle(), 0.05 * M_PI / 180);
  }
  EXPECT_LT(worst, 0.03) << "3.5 m driven in 0.7 s";
  EXPECT_EQ(counter(h, "keyframes_made"), 4);
  EXPECT_GT(h.graph().factor_count("lidar_ground"), 0u);
  EXPECT_GT(h.graph().factor_count("lidar_surface"), 0u);
  // The window's solution keeps the keyframes on the motion too.
  for (const auto& kf : h.graph().keyframes())
    EXPECT_NEAR(kf.position.x(), kSpeed * to_seconds(kf.stamp), 0.03);
}

TEST(LidarPlugin, ATiltedLidarFindsItsGroundAndFollowsTheMotion) {
  // Pitched 12° down and rolled 8°, 0.3 m up: a lidar mounted at an angle, as KAIST's are.
  Eigen::Isometry3d T_body_lidar = Eigen::Isometry3d::Identity();
  T_body_lidar.linear() = (Eigen::AngleAxisd(12 * M_PI / 180, Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(8 * M_PI / 180, Eigen::Vector3d::UnitX()))
                              .toRotationMatrix();
  T_body_lidar.translation() = Eigen::Vector3d(0, 0, 0.3);
  Harness h(calibration(T_body_lidar), {}, "lidar");
  h.configure("{create_keyframes: always, keyframe_interval: 0.2, report_frames: true}");
  for (int k = 0; k < 8; ++k) h.feed(scan(k, {}, T_body_lidar));
  EXPECT_EQ(counter(h, "scans_without_ground"), 0);
  EXPECT_GT(h.graph().factor_count("lidar_ground"), 0u);
  ASSERT_EQ(h.frame_poses.size(), 8u);
  for (const auto& [stamp, T] : h.frame_poses) {
    EXPECT_NEAR(T.translation().x(), kSpeed * to_seconds(stamp), 0.03);
    EXPECT_LT(Eigen::AngleAxisd(T.rotation()).angle(), 0.1 * M_PI / 180);
  }
}

TEST(LidarPlugin, AttachesEachKeyframesScanWhetherItComesBeforeOrAfterTheKeyframe) {
  Harness h(calibration(), {}, "lidar");
  h.configure("{}");
  KeyframeState s;
  // Scan first, then the keyframe (an image stamped a little later).
  h.feed(scan(0));
  s.stamp = 2'000'000;
  h.add_foreign_keyframe(s);
  EXPECT_EQ(counter(h, "keyframes"), 1);
  EXPECT_EQ(h.graph().factor_count(), 0u) << "the first scan only starts the map";
  // Keyframe first (its scan is 3 ms later), slightly off the true pose as a visual estimate would be.
  s.stamp = 4 * kPeriod - 3'000'000;
  s.position = Eigen::Vector3d(kSpeed * to_seconds(s.stamp) + 0.05, 0.02, 0);
  const KeyframeId second = h.add_foreign_keyframe(s);
  EXPECT_EQ(counter(h, "keyframes"), 1) << "waiting for its scan";
  h.feed(scan(4));
  EXPECT_EQ(counter(h, "keyframes"), 2);
  EXPECT_GT(h.graph().factor_count("lidar_surface"), 50u);
  EXPECT_GT(h.graph().factor_count("lidar_ground"), 20u);
  // A keyframe with no scan near it gets none, and says so once the next scan has passed it.
  const double truth_x = kSpeed * to_seconds(s.stamp);
  s.stamp = 5 * kPeriod + 40'000'000;
  h.add_foreign_keyframe(s);
  h.feed(scan(6));
  EXPECT_EQ(counter(h, "keyframes_without_scan"), 1);
  // Factors that came after a keyframe's solve are in the next one: lidar alone puts the keyframe on the truth.
  s.stamp = 6 * kPeriod;
  s.position.x() = kSpeed * 0.6 + 0.05;
  h.add_foreign_keyframe(s);
  const auto kf = h.graph().keyframe(second);
  ASSERT_TRUE(kf);
  EXPECT_NEAR(kf->position.x(), truth_x, 0.03);
  EXPECT_NEAR(kf->position.y(), 0, 0.02);
}

TEST(LidarPlugin, BadScansWarnAndTheRunGoesOn) {
  Harness h(calibration(), {}, "lidar");
  h.configure("{create_keyframes: always, keyframe_interval: 0.1, report_frames: true}");
  for (int k = 0; k < 3; ++k) h.feed(scan(k - 3));
  h.feed(Measurement{kPeriod, "lidar", PointCloud{}});  // empty
  PointCloud nan_cloud;
  nan_cloud.points.resize(1000);
  for (auto& p : nan_cloud.points) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  h.feed(Measurement{2 * kPeriod, "lidar", nan_cloud});
  test::Scene wall_only;
  wall_only.ground = false;
  wall_only.box = false;
  h.feed(scan(3, wall_only));  // no ground
  h.feed(Measurement{4 * kPeriod, "lidar", StereoImages{}});  // not a cloud
  h.feed(scan(5));
  EXPECT_EQ(counter(h, "empty_scans"), 1);
  EXPECT_GE(counter(h, "scans_without_ground"), 2);  // the NaN cloud and the wall
  EXPECT_EQ(h.frame_poses.size(), 6u) << "every scan but the empty one and the non-cloud reports a pose";
  // After the faults it still tracks (the world is the first scan's frame, 0.3 s before stamp 0).
  for (const auto& [stamp, T] : h.frame_poses) EXPECT_NEAR(T.translation().x(), kSpeed * (to_seconds(stamp) + 0.3), 0.02);
  const auto warnings = h.warnings().entries();
  EXPECT_TRUE(warnings.count("lidar.empty_scan"));
  EXPECT_TRUE(warnings.count("lidar.no_ground"));
  EXPECT_TRUE(warnings.count("lidar.payload"));
}

}  // namespace
}  // namespace lvio::lidar
