// Tracking loss: black frames in the middle of real KITTI images must not crash, must be reported, and the
// odometry must re-initialize from the next good stereo pair and keep producing a continuous trajectory.
#include <gtest/gtest.h>

#include "lvio/kitti_raw/kitti_raw_source.hpp"
#include "lvio_test/data.hpp"
#include "lvio_test/source_harness.hpp"
#include "plugin_harness.hpp"

namespace lvio::stereo::test {
namespace {

const char* const kDrive = "kitti_raw/2011_09_26/2011_09_26_drive_0013_sync";

Measurement blacked_out(const Measurement& m) {
  Measurement black = m;
  auto& pair = std::get<StereoImages>(black.payload);
  std::fill(pair.left.pixels.begin(), pair.left.pixels.end(), 0);
  std::fill(pair.right.pixels.begin(), pair.right.pixels.end(), 0);
  return black;
}

TEST(TrackingLoss, BlackFramesAreSurvivedAndTrackingRestarts) {
  LVIO_REQUIRE_DATA(kDrive);
  lvio::test::SourceHarness sh;
  kitti_raw::KittiRawSource source;
  sh.configure(source, kitti_raw::KittiRawSource::spec(),
               "{path: '" + lvio::test::data_path(kDrive) + "', max_frames: 25}");
  PluginHarness h(source.calibration());
  h.configure();
  int frame = 0;
  bool lost_seen = false;
  while (auto m = source.next()) {
    if (m->channel != "stereo") continue;
    const bool black = frame >= 10 && frame < 13;
    h.feed(black ? blacked_out(*m) : *m);
    if (black) lost_seen = lost_seen || h.plugin().odometry()->lost();
    ++frame;
  }
  ASSERT_EQ(frame, 25);
  EXPECT_TRUE(lost_seen) << "a black image must lose tracking";
  EXPECT_FALSE(h.plugin().odometry()->lost()) << "tracking must restart on the good frames after the gap";
  EXPECT_GE(h.diagnostics().counters()["tracking_losses"], 1);
  EXPECT_EQ(h.warnings().entries().count("stereo.tracking_lost"), 1u);
  EXPECT_EQ(h.frame_poses.size(), 25u) << "every frame, lost or not, gets a pose";
  // The restart continues at the constant-velocity prediction: the trajectory does not jump.
  double worst_step = 0;
  for (auto a = h.frame_poses.begin(), b = std::next(a); b != h.frame_poses.end(); ++a, ++b)
    worst_step = std::max(worst_step, (b->second.translation() - a->second.translation()).norm());
  EXPECT_LT(worst_step, 2.0);  // the car moves about 1.2 m per frame
}

TEST(TrackingLoss, AnEmptyWorldNeverInitializesButReportsPoses) {
  Calibration cal;
  ChannelCalibration& c = cal.channels["stereo"];
  CameraIntrinsics k;
  k.width = 320;
  k.height = 240;
  k.fx = k.fy = 300;
  k.cx = 160;
  k.cy = 120;
  c.cameras = {k, k};
  c.T_left_right.translation() = Eigen::Vector3d(0.5, 0, 0);
  c.rectified = true;
  PluginHarness h(cal);
  h.configure();
  for (int i = 0; i < 5; ++i) {
    Measurement m;
    m.stamp = from_seconds(0.1 * i);
    m.channel = "stereo";
    StereoImages pair;
    pair.left = pair.right = Image{320, 240, std::vector<std::uint8_t>(320 * 240, 128)};
    m.payload = pair;
    h.feed(m);
  }
  EXPECT_TRUE(h.plugin().odometry()->lost());
  EXPECT_EQ(h.graph().keyframe_count(), 0u) << "no keyframe without landmarks";
  EXPECT_EQ(h.frame_poses.size(), 5u);
  EXPECT_GE(h.diagnostics().counters()["restart_failed"], 5);
  // A tracker that keeps failing to start says so (issue 12, defect 4): its texture_poor episode is open.
  EXPECT_EQ(h.diagnostics().health(), Health::Degraded);
  const auto episodes = h.diagnostics().episodes();
  ASSERT_EQ(episodes.size(), 1u);
  EXPECT_EQ(episodes[0].kind, "texture_poor");
  EXPECT_TRUE(episodes[0].open);
}

}  // namespace
}  // namespace lvio::stereo::test
