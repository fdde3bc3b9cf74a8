#pragma once
// Runs a composed system: merges the sources' streams in timestamp order, dispatches each measurement to its
// subscribers, applies the plugins' transactions, and runs the local and global solves. In deterministic mode all
// of that happens on the calling thread, in a fixed order, so runs are bit-identical; otherwise each plugin and
// each optimizer has a thread. Its parts are in core/src: stream_merger, plugin_slot, solve_trigger, executor
// (inline_executor, threaded_executor) and pacing.
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lvio/diagnostics.hpp"
#include "lvio/factor_graph.hpp"
#include "lvio/plugin.hpp"
#include "lvio/pose_graph.hpp"

namespace lvio {

struct SchedulerSettings {
  bool deterministic = false;  // threaded; the tests and --deterministic ask for the inline executor
  double rate = 0;                  // real-time playback rate (3 = three times faster); 0 = as fast as possible
  double silence_timeout_s = 1.0;   // a channel silent this long (or 5 periods) gets a warning
  std::size_t queue_capacity = 64;  // pending measurements per plugin before real-time playback drops the oldest
  double late_threshold_s = 0.1;    // a measurement handled this long after its playback time counts as late
  std::string trajectory_from;      // plugin whose frame poses form the trajectory; empty = first that reports
  double max_predicted_s = 5.0;     // longest stretch without that plugin's input bridged by predicted poses
  double max_lag_s = 0.3;           // as fast as possible: no plugin runs more than this far ahead of another (0: off)
  double solve_wait_s = 1.0;        // threaded: how long a keyframe's creator waits for its solve before going on
};

// Consecutive trajectory frames that no plugin measured: the pose predictor's (the IMU's) while the trajectory's
// plugin had no input.
struct PredictedSpan {
  Timestamp first = 0, last = 0;
  std::size_t frames = 0;
};

struct RunStats {
  std::size_t measurements = 0;  // dispatched
  std::size_t rejected = 0;      // dropped as invalid, duplicate or back in time
  std::size_t frames = 0;        // frame poses reported
  std::size_t keyframes = 0;
  std::size_t local_solves = 0;
  std::size_t global_solves = 0;
  std::int64_t dropped = 0;  // real-time mode: measurements a plugin could not keep up with
  std::int64_t late = 0;     // real-time mode: measurements handled past the late threshold
  Timestamp first_stamp = 0, last_stamp = 0;
  double wall_s = 0;
  double realtime_factor = 0;  // data duration / wall time
  std::vector<StampedPose> trajectory;
  std::vector<PredictedSpan> predicted;  // which of its frames were predicted
  bool interrupted = false;              // request_stop() ended the run before the sources did
};

class Scheduler {
 public:
  // The keyframe pose graph is `poses`, or one of the scheduler's own when none is given.
  Scheduler(FactorGraph& graph, SchedulerSettings settings, PoseGraph* poses = nullptr);
  ~Scheduler();
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  // `channels` maps the spec's roles to channel names (missing roles keep their own name). Both call configure()
  // and let its exception through.
  void add_source(const std::string& instance, std::shared_ptr<Source> source, const PluginSpec& spec,
                  const Params& params, const std::map<std::string, std::string>& channels = {});
  void add_plugin(const std::string& instance, std::shared_ptr<Plugin> plugin, const PluginSpec& spec,
                  const Params& params, const std::map<std::string, std::string>& channels = {});

  // Called from the dispatching thread after each measurement.
  using Progress = std::function<void(std::size_t frames, Timestamp stamp)>;
  RunStats run(const Progress& progress = {});
  // Ends run() early, as if the sources had ended: the measurements already dispatched are handled, the plugins
  // finish, and the run's results are complete for them. Safe from any thread and from a signal handler.
  void request_stop();

  std::optional<std::size_t> expected_frames() const;
  std::vector<StampedPose> ground_truth() const;
  const TimingTable& timings() const;
  const WarningLog& warnings() const;
  std::vector<const Diagnostics*> diagnostics() const;
  const SchedulerSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lvio
