#pragma once
// One plugin instance as the core runs it: its PluginContext, its queue of tasks (measurements and events), its
// workers, and its isolation: an exception from any of its callbacks marks it Failed and the run goes on without
// it. A plugin that made a keyframe takes only events until that keyframe's solve (`awaiting`), so its next
// measurement meets the solved map; the executors honour that hold (executor.hpp). The slot is run by one thread
// at a time: the plugin's own in threaded runs, the dispatching thread in deterministic ones.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "lvio/plugin.hpp"

namespace lvio {

using Clock = std::chrono::steady_clock;

struct Task {
  std::function<void()> fn;
  std::function<void()> after;  // runs even when the plugin has failed (the solve trigger counts on it)
  bool measurement = false;
  Clock::time_point due{};
  Timestamp stamp = 0;  // of the measurement
};

struct Worker {
  std::string name;
  std::function<bool()> step;
  std::thread thread;
  std::mutex m;
  std::condition_variable cv;
  bool woken = false;
  bool stop = false;
};

class PluginSlot;

// What a slot's context asks of the scheduler around it.
class SlotHost {
 public:
  virtual ~SlotHost() = default;
  virtual bool running() const = 0;
  virtual FactorGraph& graph() = 0;
  virtual PoseGraph& poses() = 0;
  virtual void submit(PluginSlot& from, const Transaction& tx) = 0;
  virtual void defer_answer(PluginSlot& from, KeyframeId id) = 0;
  virtual std::function<void()> wake_function(Worker& worker) = 0;
  virtual void report_frame_pose(PluginSlot& from, Timestamp stamp, const Eigen::Isometry3d& T) = 0;
  virtual void request_global(WindowMotion window) = 0;
  virtual void provide_pose_prediction(PluginSlot& from, PosePredictor predictor) = 0;
  virtual std::optional<Eigen::Isometry3d> predict_pose(Timestamp stamp) const = 0;
  virtual void publish(PluginSlot& from, MeasurementPtr m) = 0;
  virtual const Calibration& calibration() const = 0;
  virtual void failed(PluginSlot& slot) = 0;  // the slot has just been marked Failed
};

class PluginSlot final : public PluginContext {
 public:
  PluginSlot(SlotHost& host, std::string name, std::shared_ptr<Plugin> plugin,
             std::map<std::string, std::string> channels, TimingTable& timings, WarningLog& warnings);

  // PluginContext.
  const std::string& instance_name() const override { return name_; }
  std::string channel(const std::string& role) const override;
  void subscribe(const std::string& channel, Callback callback) override;
  std::function<void()> spawn_worker(const std::string& name, std::function<bool()> step) override;
  const FactorGraph& graph() const override { return host_.graph(); }
  void register_family(const std::string& family, const FamilyOptions& defaults) override;
  Transaction transaction() override { return host_.graph().transaction(); }
  void submit(const Transaction& tx) override { host_.submit(*this, tx); }
  void defer_answer(KeyframeId id) override { host_.defer_answer(*this, id); }
  const PoseGraph& pose_graph() const override { return host_.poses(); }
  void register_pose_graph_family(const std::string& family, const FamilyOptions& defaults) override {
    host_.poses().register_family(family, defaults);
  }
  Transaction pose_graph_transaction() override { return host_.poses().transaction(); }
  void submit_to_pose_graph(const Transaction& tx) override { host_.poses().apply(tx); }
  void report_frame_pose(Timestamp stamp, const Eigen::Isometry3d& T) override {
    host_.report_frame_pose(*this, stamp, T);
  }
  void request_global_optimization(WindowMotion window = WindowMotion::Hold) override { host_.request_global(window); }
  void provide_pose_prediction(PosePredictor p) override { host_.provide_pose_prediction(*this, std::move(p)); }
  std::optional<Eigen::Isometry3d> predict_pose(Timestamp stamp) const override { return host_.predict_pose(stamp); }
  void publish(MeasurementPtr m) override;
  Diagnostics& diagnostics() override { return diag_; }
  const ChannelCalibration& calibration(const std::string& channel) const override;
  const std::string& body_frame() const override { return host_.calibration().body_frame; }

  // The core's side.
  Plugin& plugin() { return *plugin_; }
  Diagnostics& diag() { return diag_; }
  const std::vector<std::pair<std::string, Callback>>& subscriptions() const { return subscriptions_; }
  void add_output(const std::string& channel) { outputs_.insert(channel); }
  const std::set<std::string>& outputs() const { return outputs_; }
  std::vector<std::unique_ptr<Worker>>& workers() { return workers_; }
  bool failed() const { return failed_; }
  // Runs one task: its function unless the plugin has failed (an exception marks it Failed), then `after`.
  void run(Task& task);
  // Runs a worker's steps until it has nothing left; an exception marks the plugin Failed.
  void run_worker(Worker& w);
  // True while called from inside one of this slot's tasks.
  bool in_task() const { return task_thread_.load() == std::this_thread::get_id(); }

  // The executors' per-slot state, guarded by `m` in threaded runs.
  std::mutex m;
  std::condition_variable cv, space, handled;  // handled: a measurement's task has just finished
  std::deque<Task> queue;
  std::size_t queued_measurements = 0;
  std::optional<Timestamp> running_stamp;  // the measurement being handled
  bool stop = false;
  std::thread thread;
  // The keyframe this plugin made whose solve it has not seen yet (0: none), and when threaded runs stop waiting.
  // Touched only by the thread running the slot's tasks.
  KeyframeId awaiting = 0;
  Clock::time_point awaiting_deadline{};

 private:
  void fail(const std::string& what);

  SlotHost& host_;
  std::string name_;
  std::shared_ptr<Plugin> plugin_;
  std::map<std::string, std::string> channels_;
  Diagnostics diag_;
  std::vector<std::pair<std::string, Callback>> subscriptions_;
  std::set<std::string> outputs_;  // channels of the spec's output roles
  std::vector<std::unique_ptr<Worker>> workers_;
  std::atomic<bool> failed_{false};
  std::atomic<std::thread::id> task_thread_{};
};

}  // namespace lvio
