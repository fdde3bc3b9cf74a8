#include <gtest/gtest.h>

#include "lvio/host/system.hpp"

namespace {
using namespace lvio;

const std::string kDemo = std::string(LVIO_SOURCE_DIR) + "/configs/synthetic_odometry.yaml";

SystemOptions options(bool deterministic = true) {
  SystemOptions o;
  o.deterministic = deterministic;
  o.extra_plugin_dirs = {LVIO_PLUGIN_DIR, LVIO_TEST_PLUGIN_DIR};
  return o;
}

double rmse_vs_truth(System& sys, const RunStats& stats) {
  const auto truth = sys.scheduler().ground_truth();
  std::map<Timestamp, Eigen::Vector3d> gt;
  for (const auto& p : truth) gt[p.stamp] = p.pose.translation();
  double sum = 0;
  for (const auto& p : stats.trajectory) sum += (p.pose.translation() - gt.at(p.stamp)).squaredNorm();
  return std::sqrt(sum / static_cast<double>(stats.trajectory.size()));
}

std::string config_error(const std::string& yaml, SystemOptions o = options()) {
  try {
    System sys(parse_config_text(yaml, "test.yaml"), o);
  } catch (const std::exception& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  return "(no error)";
}

// The toy end-to-end case: the position_prior plugin adds factors that move the keyframe states onto the fixes.
TEST(SystemEndToEnd, PositionFactorsPullTheDriftingTrajectoryToTruth) {
  ConfigNode with = load_config_file(kDemo);
  ConfigNode without = with;
  apply_override(without, "graph.families.position.weight=0");

  System fused(with, options()), odometry_only(without, options());
  const auto a = fused.scheduler().run(), b = odometry_only.scheduler().run();
  ASSERT_EQ(a.frames, 601u);
  ASSERT_EQ(b.frames, 601u);
  const double fused_rmse = rmse_vs_truth(fused, a), drift_rmse = rmse_vs_truth(odometry_only, b);
  EXPECT_LT(fused_rmse, 0.8);
  EXPECT_GT(drift_rmse, 2.0);
  EXPECT_LT(fused_rmse * 3, drift_rmse);
  EXPECT_GT(a.global_solves, 0u);
  EXPECT_EQ(b.global_solves, a.global_solves);
}

TEST(SystemEndToEnd, DeterministicRunsAreBitIdentical) {
  const ConfigNode cfg = load_config_file(kDemo);
  System first(cfg, options()), second(cfg, options());
  const auto a = first.scheduler().run(), b = second.scheduler().run();
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    ASSERT_EQ(a.trajectory[i].stamp, b.trajectory[i].stamp);
    ASSERT_EQ(
        0, std::memcmp(a.trajectory[i].pose.matrix().data(), b.trajectory[i].pose.matrix().data(), sizeof(double) * 16))
        << "frame " << i << "\n" << a.trajectory[i].pose.matrix() << "\n" << b.trajectory[i].pose.matrix() << "\nstamp " << a.trajectory[i].stamp;
  }
}

TEST(SystemEndToEnd, ThreadedRunProducesTheSameFrames) {
  System sys(load_config_file(kDemo), options(false));
  const auto stats = sys.scheduler().run();
  EXPECT_EQ(stats.frames, 601u);
  EXPECT_LT(rmse_vs_truth(sys, stats), 0.8);
}

TEST(SystemEndToEnd, SilentSensorDegradesButDoesNotStop) {
  ConfigNode cfg = load_config_file(kDemo);
  apply_override(cfg, "sources.synthetic.fix_blackout=[20, 40]");
  System sys(cfg, options());
  const auto stats = sys.scheduler().run();
  EXPECT_EQ(stats.frames, 601u);
  const auto w = sys.scheduler().warnings().entries();
  ASSERT_TRUE(w.count("stream.fix.silent"));
  EXPECT_LT(rmse_vs_truth(sys, stats), 2.0);
}

TEST(SystemConfig, ErrorsNameTheKey) {
  EXPECT_EQ(config_error("sources: {}\n"), "test.yaml:1: sources: expected a map with at least one data source");
  EXPECT_NE(config_error("sourcez: {}\n").find("test.yaml:1: sourcez: unknown key"), std::string::npos);
  EXPECT_NE(config_error("sources: {nope: {}}\n").find("liblvio_nope.so: unknown plugin 'nope'"), std::string::npos);
  EXPECT_NE(config_error("sources: {synthetic: {duration: -1}}\n")
                .find("test.yaml:1: sources.synthetic.duration: expected number in [0.1, 36000] in s"),
            std::string::npos);
  EXPECT_NE(config_error("sources: {synthetic: {}}\nplugins: {odometry: {channels: {odm: odom}}}\n")
                .find("odometry: channels.odm: not a channel role"),
            std::string::npos);
  EXPECT_NE(config_error("sources: {synthetic: {}}\ngraph: {families: {visual: {weight: 2}}}\n")
                .find("graph.families.visual: no plugin registers this family (registered: none)"),
            std::string::npos);
  EXPECT_NE(config_error("sources: {synthetic: {}}\nplugins: {odometry: {}}\ngraph: {families: {odometry: "
                         "{weight: -2}}}\n")
                .find("graph.families.odometry.weight: expected number in [0, inf]"),
            std::string::npos);
  EXPECT_NE(config_error("sources: {synthetic: {}}\nscheduler: {queue_capacity: 0}\n")
                .find("scheduler.queue_capacity: expected integer in [1, 100000]"),
            std::string::npos);
}

TEST(SystemConfig, ConfigureFailureNamesThePluginFile) {
  const auto msg = config_error("sources: {synthetic: {}}\nplugins: {throws_on_configure: {}}\n");
  EXPECT_NE(msg.find("liblvio_throws_on_configure.so: plugins.throws_on_configure: configure failed: calibration "
                     "file missing"),
            std::string::npos)
      << msg;
  EXPECT_NE(config_error("sources: {synthetic: {odom_blackout: [5, 1]}}\n")
                .find("sources.synthetic.odom_blackout: expected [start, end] with end > start"),
            std::string::npos);
}

// Issue 12, defects 2 and 3: a factory that returns nullptr crashed the host; a describe() that throws gave its
// message with no library named.
TEST(SystemConfig, AFactoryWithoutAPluginOrADescribeThatThrowsNamesTheLibrary) {
  const auto null_factory = config_error("sources: {synthetic: {}}\nplugins: {null_factory: {}}\n");
  EXPECT_NE(null_factory.find("liblvio_null_factory.so: plugins.null_factory: its factory returned no plugin"),
            std::string::npos)
      << null_factory;
  const auto describe = config_error("sources: {synthetic: {}}\nplugins: {throws_on_describe: {}}\n");
  EXPECT_NE(describe.find("liblvio_throws_on_describe.so: describe() failed: spec table is broken"), std::string::npos)
      << describe;
}

TEST(SystemConfig, DatasetNeedsASourceWithAPath) {
  SystemOptions o = options();
  o.dataset = "/data/kitti";
  EXPECT_EQ(config_error("sources: {synthetic: {}}\n", o), "--dataset: no source in this config takes a dataset path");
}

TEST(SystemConfig, InstancesCanShareALibrary) {
  System sys(parse_config_text("sources: {synthetic: {}}\n"
                               "plugins: {first: {plugin: odometry}, second: {plugin: odometry, "
                               "keyframe_interval: 0.5}}\n",
                               "test.yaml"),
             options());
  EXPECT_EQ(sys.graph().family_names(), std::vector<std::string>{"odometry"});
}

}  // namespace
