#pragma once
// Runs the stereo plugin outside the scheduler: a PluginContext over a real FactorGraph, with the local solve run
// after each keyframe as the core would (after every plugin handled the keyframe), so the tests see the same
// sliding-window behaviour as fusion_host, deterministically.
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "lvio/config.hpp"
#include "lvio/plugin.hpp"
#include "stereo_plugin.hpp"

namespace lvio::stereo::test {

class PluginHarness final : public PluginContext {
 public:
  PluginHarness(Calibration cal, SolverSettings settings = {})
      : calibration_(std::move(cal)), graph_(settings), diag_("stereo", timings_, warnings_) {}

  // Validates `yaml` against the plugin's spec, then configures it.
  void configure(const std::string& yaml = "{}") {
    const ConfigNode node = parse_config_text(yaml, "test.yaml");
    plugin_.configure(*this, resolve_params(&node, StereoPlugin::spec().params, "plugins.stereo", {"channels"}));
  }
  // Delivers one measurement, then runs the local solve if a keyframe was added.
  void feed(const Measurement& m) {
    const auto it = subscribers_.find(m.channel);
    if (it == subscribers_.end()) return;
    it->second(m);
    for (auto& w : workers_)
      while (w()) {
      }
    if (pending_solve_) {
      pending_solve_ = false;
      OptimizationEvent ev;
      ev.report = graph_.solve_local();
      plugin_.on_optimized(ev);
    }
  }

  const std::string& instance_name() const override { return name_; }
  std::string channel(const std::string& role) const override { return role; }
  void subscribe(const std::string& channel, Callback callback) override { subscribers_[channel] = std::move(callback); }
  // Workers step inline after each measurement, as in deterministic mode.
  std::function<void()> spawn_worker(const std::string&, std::function<bool()> step) override {
    workers_.push_back(std::move(step));
    return [] {};
  }
  FactorGraph& graph() override { return graph_; }
  KeyframeId add_keyframe(const KeyframeState& initial) override {
    pending_solve_ = true;
    return graph_.add_keyframe(initial);
  }
  bool wait_for_local_solve(KeyframeId, double) override { return true; }  // solves run inline, as deterministic
  void report_frame_pose(Timestamp stamp, const Eigen::Isometry3d& T) override { frame_poses[stamp] = T; }
  void request_global_optimization() override {}
  void provide_pose_prediction(PosePredictor p) override { predictor = std::move(p); }
  std::optional<Eigen::Isometry3d> predict_pose(Timestamp stamp) const override {
    return predictor ? predictor(stamp) : std::nullopt;
  }
  void publish(MeasurementPtr m) override { published.push_back(std::move(m)); }
  Diagnostics& diagnostics() override { return diag_; }
  bool deterministic() const override { return true; }
  const ChannelCalibration& calibration(const std::string& channel) const override {
    return calibration_.channels.at(channel);
  }
  const std::string& body_frame() const override { return calibration_.body_frame; }

  const StereoPlugin& plugin() const { return plugin_; }
  const WarningLog& warnings() const { return warnings_; }
  const TimingTable& timings() const { return timings_; }

  std::map<Timestamp, Eigen::Isometry3d> frame_poses;
  std::vector<MeasurementPtr> published;
  PosePredictor predictor;

 private:
  std::string name_ = "stereo";
  Calibration calibration_;
  FactorGraph graph_;
  TimingTable timings_;
  WarningLog warnings_;
  Diagnostics diag_;
  StereoPlugin plugin_;
  std::map<std::string, Callback> subscribers_;
  std::vector<std::function<bool()>> workers_;
  bool pending_solve_ = false;
};

// The ground-truth pose nearest a stamp, if one is within `tolerance_s`.
inline const StampedPose* truth_at(const std::vector<StampedPose>& truth, Timestamp stamp, double tolerance_s = 0.006) {
  const StampedPose* best = nullptr;
  for (const auto& p : truth)
    if (!best || std::llabs(p.stamp - stamp) < std::llabs(best->stamp - stamp)) best = &p;
  return best && std::llabs(best->stamp - stamp) <= from_seconds(tolerance_s) ? best : nullptr;
}

// Relative motion error between two stamps: translation (m) and rotation (deg), estimate against truth.
struct RelativeError {
  double translation = 0, rotation_deg = 0, truth_distance = 0;
};
inline RelativeError relative_error(const Eigen::Isometry3d& est_a, const Eigen::Isometry3d& est_b,
                                    const Eigen::Isometry3d& gt_a, const Eigen::Isometry3d& gt_b) {
  const Eigen::Isometry3d d_est = est_a.inverse() * est_b, d_gt = gt_a.inverse() * gt_b;
  const Eigen::Isometry3d e = d_gt.inverse() * d_est;
  return {e.translation().norm(), Eigen::AngleAxisd(e.rotation()).angle() * 180 / M_PI, d_gt.translation().norm()};
}

}  // namespace lvio::stereo::test
