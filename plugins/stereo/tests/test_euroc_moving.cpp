// Real EuRoC V1_01 while moving (10 distorted, unrectified stereo pairs at 20 Hz, Vicon/Leica ground truth): the
// whole visual pipeline (radtan undistortion, epipolar stereo matching, KLT, PnP, window BA) must recover the
// motion over the 10 frames.
#include <gtest/gtest.h>

#include <cstdio>

#include "lvio/euroc/euroc_source.hpp"
#include "lvio_test/data.hpp"
#include "lvio_test/source_harness.hpp"
#include "plugin_harness.hpp"

namespace lvio::stereo::test {
namespace {

TEST(EurocMoving, RelativeMotionOverTenPairsAgreesWithGroundTruth) {
  LVIO_REQUIRE_DATA("euroc_v101_moving/mav0");
  lvio::test::SourceHarness sh;
  euroc::EurocSource source;
  sh.configure(source, euroc::EurocSource::spec(), "{path: '" + lvio::test::data_path("euroc_v101_moving") + "'}");
  PluginHarness h(source.calibration());
  h.configure();
  int frames = 0;
  while (auto m = source.next()) {
    if (m->channel != "stereo") continue;
    h.feed(*m);
    ++frames;
    EXPECT_GT(h.plugin().odometry()->tracked(), 60u) << "frame " << frames;
  }
  ASSERT_EQ(frames, 10);
  ASSERT_EQ(h.frame_poses.size(), 10u);
  const auto truth = source.ground_truth();
  const auto& [t0, est0] = *h.frame_poses.begin();
  const StampedPose* gt0 = truth_at(truth, t0);
  ASSERT_NE(gt0, nullptr);
  double worst_t = 0, worst_r = 0, travelled = 0;
  for (const auto& [t, est] : h.frame_poses) {
    const StampedPose* gt = truth_at(truth, t);
    ASSERT_NE(gt, nullptr);
    const RelativeError e = relative_error(est0, est, gt0->pose, gt->pose);
    std::printf("  t+%.2f s: truth moved %.3f m, error %.3f m, %.2f deg\n", to_seconds(t - t0), e.truth_distance,
                e.translation, e.rotation_deg);
    worst_t = std::max(worst_t, e.translation);
    worst_r = std::max(worst_r, e.rotation_deg);
    travelled = e.truth_distance;
  }
  // Measured (README, Real-data bounds): 0.178 m travelled, worst error 8 mm and 0.18 deg. The bounds leave about
  // 2.5x margin: 2 cm is 11 % of the motion.
  EXPECT_GT(travelled, 0.15) << "the excerpt is supposed to move";
  EXPECT_LT(worst_t, 0.02);
  EXPECT_LT(worst_r, 0.5);
  EXPECT_EQ(h.plugin().odometry()->lost(), false);
  EXPECT_EQ(h.diagnostics().counters()["tracking_losses"], 0);
}

}  // namespace
}  // namespace lvio::stereo::test
