// Scan-to-map registration on real KITTI HDL-64 scans of drive_0013: a known rigid transform applied to a scan is
// recovered, and consecutive scans register to the RTK/INS ground-truth motion. Also a corridor, where the
// registration must report the axis it cannot see and leave it where the prediction put it.
#include <gtest/gtest.h>

#include <cmath>

#include "lvio/kitti_raw/kitti_raw_source.hpp"
#include "lvio/so3.hpp"
#include "lvio_test/data.hpp"
#include "lvio_test/source_harness.hpp"
#include "scan_registration.hpp"

namespace lvio::lidar {
namespace {

const char* const kDrive = "kitti_raw/2011_09_26/2011_09_26_drive_0013_sync";

struct Drive {
  Eigen::Isometry3d T_body_velo;
  std::vector<std::pair<Timestamp, PointCloud>> scans;
  std::vector<StampedPose> truth;

  Drive() {
    lvio::test::SourceHarness harness;
    kitti_raw::KittiRawSource source;
    harness.configure(source, kitti_raw::KittiRawSource::spec(), "{path: '" + lvio::test::data_path(kDrive) + "'}");
    T_body_velo = source.calibration().channels.at("velodyne").T_body_sensor;
    truth = source.ground_truth();
    for (const auto& m : lvio::test::SourceHarness::drain(source))
      if (const auto* c = std::get_if<PointCloud>(&m->payload)) scans.emplace_back(m->stamp, *c);
  }

  // Ground truth at any stamp, interpolated (scans are stamped a few ms off the camera frames).
  Eigen::Isometry3d truth_at(Timestamp t) const {
    std::size_t i = 1;
    while (i + 1 < truth.size() && truth[i].stamp < t) ++i;
    const StampedPose &a = truth[i - 1], &b = truth[i];
    const double f = to_seconds(t - a.stamp) / to_seconds(b.stamp - a.stamp);
    return a.pose * scaled_motion(a.pose.inverse() * b.pose, f);
  }
};

Eigen::Isometry3d pose(double roll_deg, double pitch_deg, double yaw_deg, const Eigen::Vector3d& t) {
  const double d = M_PI / 180;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_deg * d, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_deg * d, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_deg * d, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = t;
  return T;
}

double angle_deg(const Eigen::Isometry3d& T) { return Eigen::AngleAxisd(T.rotation()).angle() * 180 / M_PI; }

// The sweep seen from a body moved by `motion`: every point moves by its inverse in the body frame, then the
// features are extracted again, so ring sampling and voxels differ as they would between two scans.
struct Moved {
  LocalMap map{3};
  ScanFeatures scan;
};
Moved moved_scan(const Drive& d, const Eigen::Isometry3d& motion) {
  const PointCloud& cloud = d.scans[10].second;
  Moved m;
  m.map.insert(1, extract_features(cloud, d.T_body_velo, 0, {}, ScanModel{}, FeatureOptions{}));
  const Eigen::Isometry3d to_moved_sensor = d.T_body_velo.inverse() * motion.inverse() * d.T_body_velo;
  PointCloud moved = cloud;
  for (auto& p : moved.points) {
    const Eigen::Vector3d q = to_moved_sensor * Eigen::Vector3d(p.x, p.y, p.z);
    p.x = static_cast<float>(q.x());
    p.y = static_cast<float>(q.y());
    p.z = static_cast<float>(q.z());
  }
  m.scan = extract_features(moved, d.T_body_velo, 0, {}, ScanModel{}, FeatureOptions{});
  return m;
}

TEST(Registration, RecoversAKnownTransformOfARealScan) {
  LVIO_REQUIRE_DATA(kDrive);
  const Drive d;
  ASSERT_GE(d.scans.size(), 10u);
  const Eigen::Isometry3d motion = pose(0.8, -0.6, 3.0, {0.7, -0.3, 0.08});
  const Moved m = moved_scan(d, motion);
  ASSERT_GT(m.scan.ground.size(), 50u);
  ASSERT_GT(m.scan.surface.size(), 200u);

  const RegistrationResult r = register_scan(m.scan, m.map, {Eigen::Isometry3d::Identity()},
                                             Eigen::Isometry3d::Identity(), RegistrationOptions{});
  const Eigen::Isometry3d error = motion.inverse() * r.T_world_scan;
  EXPECT_LT(error.translation().norm(), 0.02) << "recovered\n" << r.T_world_scan.matrix();
  EXPECT_LT(angle_deg(error), 0.05);
  EXPECT_EQ(r.degenerate_directions, 0);
  EXPECT_FALSE(r.coarse);
  EXPECT_LT(r.rms, 0.1);
  EXPECT_GT(r.ground_matches, 50u);
  EXPECT_GT(r.surface_matches, 200u);
}

TEST(Registration, AFarPredictionGetsACoarsePassFirst) {
  LVIO_REQUIRE_DATA(kDrive);
  const Drive d;
  // 3 m and 6 deg off: the motion of 0.3 s at highway speed with no prediction at all.
  const Eigen::Isometry3d motion = pose(0.5, 0.5, 6.0, {3.0, 0.5, 0.1});
  const Moved m = moved_scan(d, motion);
  const RegistrationResult r = register_scan(m.scan, m.map, {Eigen::Isometry3d::Identity()},
                                             Eigen::Isometry3d::Identity(), RegistrationOptions{});
  const Eigen::Isometry3d error = motion.inverse() * r.T_world_scan;
  EXPECT_TRUE(r.coarse);
  EXPECT_LT(error.translation().norm(), 0.03);
  EXPECT_LT(angle_deg(error), 0.15);
  // Without it the gates keep too few points to get there.
  RegistrationOptions no_coarse;
  no_coarse.coarse_below = 0;
  const RegistrationResult n = register_scan(m.scan, m.map, {Eigen::Isometry3d::Identity()},
                                             Eigen::Isometry3d::Identity(), no_coarse);
  EXPECT_FALSE(n.coarse);
  EXPECT_GT((motion.inverse() * n.T_world_scan).translation().norm(), 0.1);
}

TEST(Registration, ConsecutiveRealScansFollowTheGroundTruth) {
  LVIO_REQUIRE_DATA(kDrive);
  const Drive d;
  double worst_t = 0, worst_r = 0;
  Eigen::Vector3d mean_error = Eigen::Vector3d::Zero();
  int pairs = 0;
  for (std::size_t k = 5; k + 1 < d.scans.size(); k += 9) {
    const auto& [t0, c0] = d.scans[k];
    const auto& [t1, c1] = d.scans[k + 1];
    const Eigen::Isometry3d gt0 = d.truth_at(t0), gt1 = d.truth_at(t1);
    // Deskewed with the ground-truth motion, which is what the IMU prediction stands in for in a run.
    const auto sweep = [&](Timestamp ref) {
      return SweepMotion([&d, ref](double dt) { return d.truth_at(ref).inverse() * d.truth_at(ref + from_seconds(dt)); });
    };
    LocalMap map(3);
    map.insert(1, extract_features(c0, d.T_body_velo, 0, sweep(t0), ScanModel{}, FeatureOptions{}));
    const ScanFeatures scan = extract_features(c1, d.T_body_velo, 0, sweep(t1), ScanModel{}, FeatureOptions{});
    const Eigen::Isometry3d truth = gt0.inverse() * gt1;
    // Start from constant velocity, as a run without an IMU does: the previous frame's motion.
    const Eigen::Isometry3d previous = d.truth_at(d.scans[k - 1].first).inverse() * gt0;
    const RegistrationResult r =
        register_scan(scan, map, {Eigen::Isometry3d::Identity()}, previous, RegistrationOptions{});
    const Eigen::Isometry3d error = truth.inverse() * r.T_world_scan;
    worst_t = std::max(worst_t, error.translation().norm());
    mean_error += error.translation();
    ++pairs;
    worst_r = std::max(worst_r, angle_deg(error));
  }
  mean_error /= pairs;
  std::printf("consecutive scans vs ground truth: worst %.3f m, %.3f deg; mean error (%.3f, %.3f, %.3f) m\n", worst_t,
              worst_r, mean_error.x(), mean_error.y(), mean_error.z());
  // About 1.15 m per scan. Most of the error is one systematic part, 3-4 cm to the left per scan: a 2 deg heading
  // offset between the lidar's motion and the OXTS one, which the stereo camera shows on this drive too (see
  // docs/benchmarks.md). Measured: worst 0.081 m and 0.58 deg, mean error (-0.006, 0.036, -0.020) m.
  EXPECT_LT(worst_t, 0.10);
  EXPECT_LT(worst_r, 0.70);
  EXPECT_LT(std::abs(mean_error.x()), 0.02) << "the motion along the drive is not biased";
}

// Two long walls and a floor: nothing tells where along the corridor the scan is.
ScanFeatures corridor(const Eigen::Isometry3d& T_world_body, double grid_offset) {
  ScanFeatures f;
  const Eigen::Isometry3d T_body_world = T_world_body.inverse();
  for (double x = -20 + grid_offset; x < 20; x += 0.3) {
    for (double h = -1.5 + grid_offset; h < 2; h += 0.3) {
      f.surface.push_back(T_body_world * Eigen::Vector3d(x, 3.0, h));
      f.surface.push_back(T_body_world * Eigen::Vector3d(x, -3.0, h));
    }
    for (double y = -2.8 + grid_offset; y < 2.8; y += 0.6) f.ground.push_back(T_body_world * Eigen::Vector3d(x, y, -1.7));
  }
  return f;
}

TEST(Registration, ACorridorIsReportedDegenerateAndItsAxisKeepsThePrediction) {
  LocalMap map(3);
  map.insert(1, corridor(Eigen::Isometry3d::Identity(), 0.0));
  const Eigen::Isometry3d truth = pose(0, 0, 1.0, {0.5, 0.1, 0.02});
  const RegistrationResult r = register_scan(corridor(truth, 0.15), map, {Eigen::Isometry3d::Identity()},
                                             Eigen::Isometry3d::Identity(), RegistrationOptions{});
  EXPECT_GE(r.degenerate_directions, 1);
  EXPECT_GT(std::abs(r.eigenvectors(3, 0)), 0.9) << "the weakest direction should be the corridor's axis (x)";
  EXPECT_LT(std::abs(r.T_world_scan.translation().x()), 0.05) << "x must stay at the prediction";
  EXPECT_NEAR(r.T_world_scan.translation().y(), 0.1, 0.01);
  EXPECT_NEAR(r.T_world_scan.translation().z(), 0.02, 0.01);
  const Eigen::Vector3d forward = r.T_world_scan.linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(forward.y(), forward.x()) * 180 / M_PI, 1.0, 0.05);
  const std::vector<double> shares = degenerate_shares(r, map, {Eigen::Isometry3d::Identity()}, RegistrationOptions{});
  ASSERT_EQ(shares.size(), r.correspondences.size());
  for (double s : shares) EXPECT_LT(s, 0.2) << "walls and floor say nothing along the corridor";
  EXPECT_LT(r.horizontal_ratio, 0.01);
}

// The same corridor with a small wall across it 15 m ahead: its few matches fix the axis well enough for the
// per-match threshold, but the axis is still known many times worse than the cross direction (horizontal_ratio,
// which the plugin reports as a corridor). A corner of two walls as long as each other is known as well both ways.
TEST(Registration, AFewPointsAcrossACorridorLeaveItsAxisFarWeakerThanTheCrossDirection) {
  auto with_end_wall = [](const Eigen::Isometry3d& T_world_body, double grid_offset) {
    ScanFeatures f = corridor(T_world_body, grid_offset);
    const Eigen::Isometry3d T_body_world = T_world_body.inverse();
    for (double y = -1.0 + grid_offset; y < 1.0; y += 0.3)
      for (double h = -1.5 + grid_offset; h < 0.5; h += 0.3) f.surface.push_back(T_body_world * Eigen::Vector3d(15.0, y, h));
    return f;
  };
  const Eigen::Isometry3d truth = pose(0, 0, 1.0, {0.5, 0.1, 0.02});
  LocalMap map(3);
  map.insert(1, with_end_wall(Eigen::Isometry3d::Identity(), 0.0));
  const RegistrationResult r = register_scan(with_end_wall(truth, 0.15), map, {Eigen::Isometry3d::Identity()},
                                             Eigen::Isometry3d::Identity(), RegistrationOptions{});
  EXPECT_EQ(r.degenerate_directions, 0) << "smallest information per match " << r.eigenvalues(0);
  EXPECT_LT(r.horizontal_ratio, 1.0 / 16) << "an axis known 4 times worse than the cross direction";
  EXPECT_NEAR(r.T_world_scan.translation().x(), 0.5, 0.02) << "the end wall fixes the axis";

  auto corner = [](const Eigen::Isometry3d& T_world_body, double grid_offset) {
    ScanFeatures f;
    const Eigen::Isometry3d T_body_world = T_world_body.inverse();
    for (double a = -10 + grid_offset; a < 10; a += 0.3)
      for (double h = -1.5 + grid_offset; h < 2; h += 0.3) {
        f.surface.push_back(T_body_world * Eigen::Vector3d(a, 8.0, h));
        f.surface.push_back(T_body_world * Eigen::Vector3d(12.0, a, h));
      }
    for (double x = -10 + grid_offset; x < 10; x += 0.6)
      for (double y = -6 + grid_offset; y < 6; y += 0.6) f.ground.push_back(T_body_world * Eigen::Vector3d(x, y, -1.7));
    return f;
  };
  LocalMap open(3);
  open.insert(1, corner(Eigen::Isometry3d::Identity(), 0.0));
  const RegistrationResult c = register_scan(corner(truth, 0.15), open, {Eigen::Isometry3d::Identity()},
                                             Eigen::Isometry3d::Identity(), RegistrationOptions{});
  EXPECT_EQ(c.degenerate_directions, 0);
  EXPECT_GT(c.horizontal_ratio, 0.5);
}

}  // namespace
}  // namespace lvio::lidar
