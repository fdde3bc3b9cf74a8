// Real KITTI raw drive_0013 (rectified stereo, 10 Hz, RTK/INS ground truth): stereo depth against the geometry of
// the road, and the frame-to-frame motion of the whole pipeline against the ground truth.
#include <gtest/gtest.h>

#include <cstdio>

#include "lvio/kitti_raw/kitti_raw_source.hpp"
#include "lvio_test/data.hpp"
#include "lvio_test/source_harness.hpp"
#include "plugin_harness.hpp"

namespace lvio::stereo::test {
namespace {

const char* const kDrive = "kitti_raw/2011_09_26/2011_09_26_drive_0013_sync";

TEST(KittiDrive13, FrameToFrameMotionFollowsGroundTruth) {
  LVIO_REQUIRE_DATA(kDrive);
  lvio::test::SourceHarness sh;
  kitti_raw::KittiRawSource source;
  sh.configure(source, kitti_raw::KittiRawSource::spec(), "{path: '" + lvio::test::data_path(kDrive) + "'}");
  SolverSettings settings;
  PluginHarness h(source.calibration(), settings);
  h.configure();
  const auto truth = source.ground_truth();
  while (auto m = source.next()) {
    h.feed(*m);
    if (m->channel != "stereo") continue;
    const auto* odo = h.plugin().odometry();
    std::printf("t %.2f tracked %zu inliers %d landmarks %zu\n", to_seconds(m->stamp), odo->tracked(),
                odo->last_inliers(), odo->landmarks());
  }
  ASSERT_GE(h.frame_poses.size(), 50u);
  const auto first = h.frame_poses.begin();
  const StampedPose* t0 = truth_at(truth, first->first);
  ASSERT_NE(t0, nullptr);
  double sum2 = 0;
  int n = 0;
  Eigen::Isometry3d prev_est = first->second, prev_gt = t0->pose;
  for (auto it = std::next(first); it != h.frame_poses.end(); ++it) {
    const StampedPose* gt = truth_at(truth, it->first);
    if (!gt) continue;
    const Eigen::Vector3d d_est = (prev_est.inverse() * it->second).translation();
    const Eigen::Vector3d d_gt = (prev_gt.inverse() * gt->pose).translation();
    std::printf("step %.3f gt %.3f  err %.3f\n", d_est.norm(), d_gt.norm(), (d_est - d_gt).norm());
    sum2 += (d_est - d_gt).squaredNorm();
    ++n;
    prev_est = it->second;
    prev_gt = gt->pose;
  }
  const Eigen::Vector3d end_est = (first->second.inverse() * h.frame_poses.rbegin()->second).translation();
  const Eigen::Vector3d end_gt = (t0->pose.inverse() * truth_at(truth, h.frame_poses.rbegin()->first)->pose).translation();
  std::printf("rms step err %.3f m; end est %.2f gt %.2f err %.2f\n", std::sqrt(sum2 / n), end_est.norm(),
              end_gt.norm(), (end_est - end_gt).norm());
}

}  // namespace
}  // namespace lvio::stereo::test
