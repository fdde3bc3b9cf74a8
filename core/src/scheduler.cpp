// The scheduler composes the run's parts: the merged, checked stream (stream_merger.hpp), a slot per plugin
// (plugin_slot.hpp), the solve trigger (solve_trigger.hpp), an executor, inline or threaded (executor.hpp), with
// its pacing (pacing.hpp), and the global optimizer. What is left here is the wiring: a measurement goes to its
// subscribers, a transaction to the graph, a keyframe to every plugin and to the trigger, a solve's event back to
// every plugin.
#include "lvio/host/scheduler.hpp"

#include <atomic>
#include <mutex>
#include <set>

#include "executor.hpp"
#include "frame_gaps.hpp"
#include "global_optimizer.hpp"
#include "lvio/host/config.hpp"
#include "stream_merger.hpp"
#include "trajectory_recorder.hpp"

namespace lvio {
namespace {

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

struct Scheduler::Impl final : SlotHost {
  Impl(FactorGraph& g, SchedulerSettings s, PoseGraph* p)
      : graph_(g),
        own_poses(p ? nullptr : std::make_unique<PoseGraph>()),
        poses_(p ? *p : *own_poses),
        global_optimizer(graph_, poses_),
        settings(std::move(s)),
        recorder(g, settings.trajectory_from),
        frame_gaps(from_seconds(settings.max_predicted_s)),
        merger(timings, warnings, settings.silence_timeout_s),
        trigger([this] { executor->request_solve(false); }) {
    const Executor::Work work{[this](bool global) { optimize(global); },
                              [this](const std::vector<SolveTrigger::Owner>& who) { answers_expired(who); }};
    executor = settings.deterministic ? make_inline_executor(settings, trigger, work)
                                      : make_threaded_executor(settings, trigger, work);
  }

  // ---- SlotHost ----
  bool running() const override { return running_; }
  FactorGraph& graph() override { return graph_; }
  PoseGraph& poses() override { return poses_; }
  void submit(PluginSlot& from, const Transaction& tx) override {
    graph_.apply(tx);  // throws before changing anything
    for (KeyframeId k : tx.answers()) trigger.answered(k, from.instance_name());
    for (const KeyframeState& s : tx.keyframes()) keyframe_added(from, s);
  }
  void defer_answer(PluginSlot& from, KeyframeId id) override { trigger.defer(id, from.instance_name()); }
  std::function<void()> wake_function(Worker& worker) override { return executor->wake_function(worker); }
  void report_frame_pose(PluginSlot& from, Timestamp stamp, const Eigen::Isometry3d& T) override {
    recorder.report(from.instance_name(), stamp, T);
  }
  void request_global(WindowMotion window) override {
    global_optimizer.request(window);
    executor->request_solve(true);
  }
  void provide_pose_prediction(PluginSlot& from, PosePredictor p) override {
    auto next = p ? std::make_shared<const PosePredictor>(std::move(p)) : nullptr;
    std::lock_guard lock(predictor_m);
    predictor_slot = next ? &from : nullptr;
    predictor = std::move(next);
  }
  std::optional<Eigen::Isometry3d> predict_pose(Timestamp stamp) const override {
    std::shared_ptr<const PosePredictor> p;
    PluginSlot* provider = nullptr;
    {
      std::lock_guard lock(predictor_m);
      p = predictor;
      provider = predictor_slot;
    }
    if (!p) return std::nullopt;
    // The provider first takes in what it was sent up to the stamp (its own thread asking cannot wait on itself).
    if (provider && !provider->in_task()) executor->wait_handled(*provider, stamp);
    // Called outside the lock: the provider takes its own.
    return (*p)(stamp);
  }
  void publish(PluginSlot&, MeasurementPtr m) override { dispatch(m, false, Clock::now()); }
  const Calibration& calibration() const override { return merger.calibration(); }
  void failed(PluginSlot& slot) override { trigger.release(slot.instance_name()); }  // it answers for nothing now

  // ---- keyframes and solves ----
  // Every other plugin hears of the keyframe and owes its solve an answer; the creator's factors came with it,
  // and its measurements wait for that solve.
  void keyframe_added(PluginSlot& creator, const KeyframeState& s) {
    global_optimizer.keyframe_added(s.id, s);
    {
      std::lock_guard lock(stats_mutex);
      ++stats.keyframes;
    }
    if (creator.in_task()) executor->hold(creator, s.id);  // a worker's keyframe does not hold the plugin
    std::vector<SolveTrigger::Owner> owed;
    for (auto& slot : slots)
      if (slot.get() != &creator && !slot->failed()) owed.push_back(slot->instance_name());
    trigger.open(s.id, s.stamp, owed);
    const KeyframeEvent ev{s.id, s.stamp, creator.instance_name()};
    for (auto& slot : slots) {
      PluginSlot* target = slot.get();
      std::function<void()> after;
      if (target != &creator) after = [this, target, id = s.id] { trigger.handled(id, target->instance_name()); };
      executor->post(*target, Task{[target, ev] { target->plugin().on_keyframe(ev); }, after, false, {}});
    }
  }

  void answers_expired(const std::vector<SolveTrigger::Owner>& owners) {
    for (const auto& who : owners)
      for (auto& slot : slots)
        if (slot->instance_name() == who) {
          slot->diag().count("answer_timeouts");
          slot->diag().warn("answer_timeout",
                            "its factors for a keyframe did not come within scheduler.solve_wait; the keyframe was "
                            "solved without them");
        }
  }

  void optimize(bool global) {
    // Factors added to the window since its last solve (a fix matched at the end of a run) count first.
    if (global) optimize(false);
    const auto start = Clock::now();
    // Keyframes whose answers were all in when the solve started are in it, whatever it reports.
    const KeyframeId ready = global ? 0 : trigger.ready_through();
    SolveReport report = global ? global_optimizer.solve() : graph_.solve_local();
    if (!global) global_optimizer.window_solved(report);
    const KeyframeId through =
        std::max(ready, global || report.free_keyframes.empty() ? KeyframeId{0} : report.free_keyframes.back());
    if (report.ran) {
      timings.record(global ? "core.global_optimization" : "core.local_optimization", ms_since(start));
      {
        std::lock_guard lock(stats_mutex);
        ++(global ? stats.global_solves : stats.local_solves);
      }
      const OptimizationEvent ev{global, std::move(report)};
      for (auto& slot : slots) {
        PluginSlot* target = slot.get();
        executor->post(*target, Task{[target, ev] { target->plugin().on_optimized(ev); }, {}, false, {}});
      }
    }
    if (through) executor->solved(through);  // after the events: a slot that sees its keyframe solved finds it
  }

  // ---- the stream ----
  // Queues m for every subscriber of its channel. Source measurements count against the queue capacity; plugin
  // outputs do not, so two plugins publishing to each other can never block one another.
  void dispatch(const MeasurementPtr& m, bool from_source, Clock::time_point due) {
    for (auto& slot : slots)
      for (const auto& [channel, callback] : slot->subscriptions()) {
        if (channel != m->channel) continue;
        PluginSlot* target = slot.get();
        const PluginContext::Callback* cb = &callback;
        executor->post(*target, Task{[this, target, cb, m] {
                                       const auto t0 = Clock::now();
                                       (*cb)(*m);
                                       timings.record(target->instance_name() + "." + m->channel, ms_since(t0));
                                     },
                                     {},
                                     from_source,
                                     due,
                                     m->stamp});
      }
  }

  // Frames the trajectory's plugin never got, its input silent (a camera outage), come from the pose predictor
  // when there is one, each flagged as predicted, with one warning per outage.
  void predict_missed_frames(const Measurement& m) {
    const std::string main = recorder.main();
    if (main.empty()) return;
    if (!main_slot || main_slot->instance_name() != main) {
      main_slot = nullptr;
      for (auto& slot : slots)
        if (slot->instance_name() == main) main_slot = slot.get();
      if (!main_slot) return;
    }
    // Its frames come from its first subscription (lvio/plugin.hpp); its others (the stereo's lidar sweeps) say
    // nothing about an outage of that input.
    const auto& subscriptions = main_slot->subscriptions();
    if (subscriptions.empty()) return;
    // The input's own return ends an outage too: the frames it left behind are predicted first.
    const bool input = subscriptions.front().first == m.channel;
    for (Timestamp s : frame_gaps.missed(m.stamp)) {
      const auto pose = predict_pose(s);
      if (!pose) continue;
      if (!predicting)
        warnings.warn("trajectory.predicted", "no input for '" + main + "' after t=" +
                                                  std::to_string(to_seconds(s - frame_gaps.period())) +
                                                  " s: frames predicted (summary.json: predicted_spans)");
      predicting = true;
      recorder.add_predicted(s, *pose, frame_gaps.period() / 2);
    }
    if (input) {
      frame_gaps.input(m.stamp);
      predicting = false;
    }
  }

  void check_channels() const {
    std::set<std::string> published = merger.published();
    for (auto& slot : slots) published.insert(slot->outputs().begin(), slot->outputs().end());
    for (auto& slot : slots)
      for (const auto& [ch, cb] : slot->subscriptions()) {
        if (published.count(ch)) continue;
        std::string list;
        for (const auto& p : published) list += (list.empty() ? "" : ", ") + p;
        throw ConfigError("plugins." + slot->instance_name() + ": subscribes to channel '" + ch +
                          "', which no source publishes (published: " + (list.empty() ? "none" : list) + ")");
      }
  }

  RunStats run(const Progress& progress) {
    if (running_) throw std::logic_error("Scheduler::run called twice");
    check_channels();
    std::set<std::string> subscribed;
    std::vector<PluginSlot*> raw;
    for (auto& slot : slots) {
      raw.push_back(slot.get());
      for (const auto& [ch, cb] : slot->subscriptions()) subscribed.insert(ch);
    }
    merger.set_subscribed(subscribed);
    running_ = true;
    const auto wall_start = Clock::now();
    executor->start(raw);
    while (!stop_requested.load(std::memory_order_relaxed)) {
      MeasurementPtr m = merger.next();
      if (!m) break;
      if (stats.measurements++ == 0) stats.first_stamp = m->stamp;
      stats.last_stamp = m->stamp;
      dispatch(m, true, executor->pace(m->stamp));
      executor->dispatched();
      predict_missed_frames(*m);
      if (progress) progress(recorder.frame_count(), m->stamp);
    }
    executor->quiesce();
    trigger.close();  // the stream has ended: no answer still owed can come
    executor->quiesce();
    for (auto& slot : slots) {
      PluginSlot* target = slot.get();
      executor->post(*target, Task{[target] { target->plugin().on_finish(); }, {}, false, {}});
    }
    executor->quiesce();
    executor->stop();

    stats.interrupted = stop_requested.load();
    stats.rejected = merger.rejected();
    stats.dropped = executor->dropped();
    stats.late = executor->late();
    stats.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
    const double span = to_seconds(stats.last_stamp - stats.first_stamp);
    stats.realtime_factor = stats.wall_s > 0 ? span / stats.wall_s : 0;
    stats.trajectory = recorder.trajectory();
    stats.frames = stats.trajectory.size();
    stats.predicted = recorder.predicted_spans();
    return stats;
  }

  FactorGraph& graph_;
  std::unique_ptr<PoseGraph> own_poses;
  PoseGraph& poses_;
  GlobalOptimizer global_optimizer;
  SchedulerSettings settings;
  TimingTable timings;
  WarningLog warnings;
  TrajectoryRecorder recorder;
  FrameGaps frame_gaps;                // the dispatching thread's own
  PluginSlot* main_slot = nullptr;     // the recorder's main plugin, once known
  bool predicting = false;             // in an outage that got a predicted frame
  StreamMerger merger;
  SolveTrigger trigger;  // asks for a local solve whenever the oldest waiting keyframes have all their answers
  std::vector<std::unique_ptr<PluginSlot>> slots;
  std::unique_ptr<Executor> executor;  // last: stopped and destroyed before the slots it runs
  RunStats stats;
  std::mutex stats_mutex;
  bool running_ = false;
  std::atomic<bool> stop_requested{false};
  mutable std::mutex predictor_m;
  std::shared_ptr<const PosePredictor> predictor;
  PluginSlot* predictor_slot = nullptr;  // whose predictor it is
};

Scheduler::Scheduler(FactorGraph& graph, SchedulerSettings settings, PoseGraph* poses)
    : impl_(std::make_unique<Impl>(graph, std::move(settings), poses)) {
  if (impl_->settings.queue_capacity < 1) throw ConfigError("scheduler.queue_capacity must be >= 1");
  if (impl_->settings.rate < 0) throw ConfigError("scheduler rate must be >= 0");
}

Scheduler::~Scheduler() {
  impl_->executor->stop();
  // Plugins go first: their destructors may still talk to the graph and the diagnostics.
  impl_->slots.clear();
}

void Scheduler::add_source(const std::string& instance, std::shared_ptr<Source> source, const PluginSpec& spec,
                           const Params& params, const std::map<std::string, std::string>& channels) {
  impl_->merger.add(instance, std::move(source), spec, params, channels);
}

void Scheduler::add_plugin(const std::string& instance, std::shared_ptr<Plugin> plugin, const PluginSpec& spec,
                           const Params& params, const std::map<std::string, std::string>& channels) {
  const auto resolved = resolve_channels(instance, spec, channels);
  auto slot = std::make_unique<PluginSlot>(*impl_, instance, std::move(plugin), resolved, impl_->timings, impl_->warnings);
  for (const auto& c : spec.channels)
    if (c.output) slot->add_output(resolved.at(c.role));
  slot->plugin().configure(*slot, params);
  impl_->slots.push_back(std::move(slot));
}

RunStats Scheduler::run(const Progress& progress) { return impl_->run(progress); }

void Scheduler::request_stop() { impl_->stop_requested.store(true); }
std::optional<std::size_t> Scheduler::expected_frames() const { return impl_->merger.expected_frames(); }
std::vector<StampedPose> Scheduler::ground_truth() const { return impl_->merger.ground_truth(); }
const TimingTable& Scheduler::timings() const { return impl_->timings; }
const WarningLog& Scheduler::warnings() const { return impl_->warnings; }
const SchedulerSettings& Scheduler::settings() const { return impl_->settings; }

std::vector<const Diagnostics*> Scheduler::diagnostics() const {
  std::vector<const Diagnostics*> out = impl_->merger.diagnostics();
  for (const auto& s : impl_->slots) out.push_back(&s->diag());
  return out;
}

}  // namespace lvio
