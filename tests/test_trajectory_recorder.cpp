// The written trajectory: one plugin's frames, with another's filling in only while that one is silent, and the
// pose predictor's where no plugin had input (FrameGaps says which stamps).
#include <gtest/gtest.h>

#include "frame_gaps.hpp"
#include "trajectory_recorder.hpp"

namespace lvio {
namespace {

Eigen::Isometry3d at_x(double x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().x() = x;
  return T;
}

std::vector<Timestamp> stamps(const TrajectoryRecorder& r) {
  std::vector<Timestamp> out;
  for (const auto& p : r.trajectory()) out.push_back(p.stamp);
  return out;
}

constexpr Timestamp kMs = 1'000'000;

TEST(TrajectoryRecorder, AnotherPluginFillsInOnlyWhileTheFirstIsSilent) {
  FactorGraph graph;
  TrajectoryRecorder r(graph, "");
  r.report("stereo", 0, at_x(0));
  r.report("lidar", 0, at_x(0));          // the camera is reporting: ignored
  r.report("stereo", 100 * kMs, at_x(1));
  r.report("lidar", 200 * kMs, at_x(2));  // 100 ms after the camera's last frame: not silent yet
  r.report("lidar", 500 * kMs, at_x(5));  // 400 ms: silent, the lidar fills in
  r.report("lidar", 600 * kMs, at_x(6));
  r.report("lidar", 550 * kMs, at_x(5.5));  // out of order: dropped
  r.report("stereo", 600 * kMs, at_x(6));   // back: replaces the lidar's frame at the same stamp
  r.report("lidar", 700 * kMs, at_x(7));
  r.report("stereo", 700 * kMs, at_x(7));
  EXPECT_EQ(stamps(r), (std::vector<Timestamp>{0, 100 * kMs, 500 * kMs, 600 * kMs, 700 * kMs}));
}

TEST(TrajectoryRecorder, TheConfiguredPluginIsTheMainOne) {
  FactorGraph graph;
  TrajectoryRecorder r(graph, "lidar");
  r.report("stereo", 0, at_x(0));  // nothing from the lidar yet: fills in
  r.report("lidar", 100 * kMs, at_x(1));
  r.report("stereo", 200 * kMs, at_x(2));
  EXPECT_EQ(stamps(r), (std::vector<Timestamp>{0, 100 * kMs}));
}

TEST(FrameGaps, MissedStampsAreOnTheInputsGridOnceTheStreamIsHalfAPeriodPast) {
  FrameGaps g(500 * kMs);
  EXPECT_TRUE(g.missed(1000 * kMs).empty());  // no input yet: no period
  g.input(0);
  g.input(100 * kMs);
  g.input(300 * kMs);  // one dropped: the period stays 100 ms
  EXPECT_EQ(g.period(), 100 * kMs);
  EXPECT_TRUE(g.missed(440 * kMs).empty());  // the frame at 400 may still come
  EXPECT_EQ(g.missed(450 * kMs), (std::vector<Timestamp>{400 * kMs}));
  EXPECT_TRUE(g.missed(460 * kMs).empty());  // each stamp once
  // Up to 500 ms after the last input, however far the stream goes.
  EXPECT_EQ(g.missed(2000 * kMs), (std::vector<Timestamp>{500 * kMs, 600 * kMs, 700 * kMs, 800 * kMs}));
  g.input(2000 * kMs);  // back: the grid restarts from it
  EXPECT_TRUE(g.missed(2140 * kMs).empty());
  EXPECT_EQ(g.missed(2150 * kMs), (std::vector<Timestamp>{2100 * kMs}));
}

TEST(TrajectoryRecorder, PredictedFramesFillWhatNoPluginReportedAndAreFlagged) {
  FactorGraph graph;
  TrajectoryRecorder r(graph, "");
  constexpr Timestamp kHalf = 50 * kMs;
  r.report("stereo", 0, at_x(0));
  r.report("stereo", 100 * kMs, at_x(1));
  r.add_predicted(100 * kMs, at_x(9), kHalf);  // a reported frame is there: ignored
  for (Timestamp s = 200; s <= 500; s += 100) r.add_predicted(s * kMs, at_x(static_cast<double>(s) / 100), kHalf);
  r.report("lidar", 520 * kMs, at_x(5.2));  // a measured fill-in overrides the prediction within half a period
  r.report("stereo", 600 * kMs, at_x(6));
  r.report("stereo", 150 * kMs, at_x(1.5));  // a threaded plugin's late report goes in stamp order
  EXPECT_EQ(stamps(r), (std::vector<Timestamp>{0, 100 * kMs, 150 * kMs, 200 * kMs, 300 * kMs, 400 * kMs, 520 * kMs,
                                                600 * kMs}));
  const auto spans = r.predicted_spans();
  ASSERT_EQ(spans.size(), 1u);
  EXPECT_EQ(spans[0].first, 200 * kMs);
  EXPECT_EQ(spans[0].last, 400 * kMs);
  EXPECT_EQ(spans[0].frames, 3u);
}

// The IMU drifted 1 m through the outage: the predicted frames are bent, in proportion to the time since the last
// measured frame, to meet the first measured one after it.
TEST(TrajectoryRecorder, APredictedRunMeetsTheMeasuredFrameAfterItWithoutAJump) {
  FactorGraph graph;
  TrajectoryRecorder r(graph, "");
  r.report("stereo", 0, at_x(0));
  r.report("stereo", 100 * kMs, at_x(1));
  for (int k = 2; k <= 4; ++k) r.add_predicted(k * 100 * kMs, at_x(k), 50 * kMs);
  r.report("stereo", 500 * kMs, at_x(6));  // the prediction was heading for x = 5
  std::vector<double> x;
  for (const auto& p : r.trajectory()) x.push_back(p.pose.translation().x());
  const std::vector<double> expected{0, 1, 2.25, 3.5, 4.75, 6};
  ASSERT_EQ(x.size(), expected.size());
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], expected[i], 1e-9) << i;
}

}  // namespace
}  // namespace lvio
