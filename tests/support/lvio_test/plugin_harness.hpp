#pragma once
// Runs one plugin outside the scheduler: a PluginContext over a real FactorGraph, with keyframe events and the
// local solve run after each measurement as the core's deterministic mode would (once the plugin has answered for
// the keyframe), so tests see fusion_host's sliding-window behaviour without threads.
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "lvio/host/config.hpp"
#include "lvio/plugin.hpp"

namespace lvio::test {

template <class P>
class PluginHarness : public PluginContext {
 public:
  explicit PluginHarness(Calibration cal, SolverSettings settings = {}, std::string name = "plugin")
      : name_(std::move(name)), calibration_(std::move(cal)), graph_(settings), diag_(name_, timings_, warnings_) {}

  // Validates `yaml` against the plugin's spec, then configures it.
  void configure(const std::string& yaml = "{}") {
    const ConfigNode node = parse_config_text(yaml, "test.yaml");
    plugin_.configure(*this, resolve_params(&node, P::spec().params, "plugins." + name_, {"channels"}));
  }
  // Delivers one measurement, then the keyframe events it caused, then runs the local solve if a keyframe was
  // added.
  void feed(const Measurement& m) {
    const auto it = subscribers_.find(m.channel);
    if (it == subscribers_.end()) return;
    it->second(m);
    settle();
  }
  // A keyframe made by another plugin: the plugin hears of it, then the window is solved.
  KeyframeId add_foreign_keyframe(const KeyframeState& initial, const std::string& creator = "other") {
    const KeyframeId id = graph_.add_keyframe(initial);
    poses_.add_node(id, initial.stamp, initial.pose());
    plugin_.on_keyframe({id, initial.stamp, creator});
    pending_solve_ = true;
    settle();
    return id;
  }
  // Workers, then queued keyframe events, then the solve, as the core's deterministic mode orders them. The
  // solve waits while the plugin owes a deferred answer.
  void settle() {
    for (auto& w : workers_)
      while (w()) {
      }
    for (const KeyframeEvent& ev : std::exchange(own_keyframes_, {})) plugin_.on_keyframe(ev);
    if (pending_solve_ && owed_.empty()) {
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
  const FactorGraph& graph() const override { return graph_; }
  void register_family(const std::string& family, const FamilyOptions& defaults) override {
    graph_.register_family(family, defaults);
  }
  Transaction transaction() override { return graph_.transaction(); }
  void submit(const Transaction& tx) override {
    graph_.apply(tx);
    for (KeyframeId k : tx.answers()) owed_.erase(k);
    for (const KeyframeState& s : tx.keyframes()) {
      pending_solve_ = true;
      poses_.add_node(s.id, s.stamp, s.pose());
      own_keyframes_.push_back({s.id, s.stamp, name_});
    }
  }
  void defer_answer(KeyframeId id) override { owed_.insert(id); }
  const PoseGraph& pose_graph() const override { return poses_; }
  void register_pose_graph_family(const std::string& family, const FamilyOptions& defaults) override {
    poses_.register_family(family, defaults);
  }
  Transaction pose_graph_transaction() override { return poses_.transaction(); }
  void submit_to_pose_graph(const Transaction& tx) override { poses_.apply(tx); }
  void report_frame_pose(Timestamp stamp, const Eigen::Isometry3d& T) override { frame_poses[stamp] = T; }
  void request_global_optimization(WindowMotion = WindowMotion::Hold) override {}
  void provide_pose_prediction(PosePredictor p) override { predictor = std::move(p); }
  std::optional<Eigen::Isometry3d> predict_pose(Timestamp stamp) const override {
    return predictor ? predictor(stamp) : std::nullopt;
  }
  void publish(MeasurementPtr m) override { published.push_back(std::move(m)); }
  Diagnostics& diagnostics() override { return diag_; }
  const ChannelCalibration& calibration(const std::string& channel) const override {
    return calibration_.channels.at(channel);
  }
  const std::string& body_frame() const override { return calibration_.body_frame; }

  const P& plugin() const { return plugin_; }
  FactorGraph& window() { return graph_; }  // the test's own writes
  const std::set<KeyframeId>& owed() const { return owed_; }
  const WarningLog& warnings() const { return warnings_; }
  const TimingTable& timings() const { return timings_; }

  std::map<Timestamp, Eigen::Isometry3d> frame_poses;
  std::vector<MeasurementPtr> published;
  PosePredictor predictor;

 private:
  std::string name_;
  Calibration calibration_;
  PoseGraph poses_;
  FactorGraph graph_;
  TimingTable timings_;
  WarningLog warnings_;
  Diagnostics diag_;
  P plugin_;
  std::map<std::string, Callback> subscribers_;
  std::vector<std::function<bool()>> workers_;
  std::vector<KeyframeEvent> own_keyframes_;
  bool pending_solve_ = false;
  std::set<KeyframeId> owed_;  // keyframes whose answer the plugin deferred
};

}  // namespace lvio::test
