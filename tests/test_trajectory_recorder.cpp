// The written trajectory: one plugin's frames, with another's filling in only while that one is silent.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace lvio
