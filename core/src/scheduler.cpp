#include "lvio/scheduler.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "lvio/params.hpp"
#include "lvio/stream_monitor.hpp"
#include "global_optimizer.hpp"
#include "solve_trigger.hpp"
#include "trajectory_recorder.hpp"

namespace lvio {
namespace {

using Clock = std::chrono::steady_clock;

void name_thread(std::thread& t, const std::string& name) {
  pthread_setname_np(t.native_handle(), name.substr(0, 15).c_str());
}

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::map<std::string, std::string> resolve_channels(const std::string& instance, const PluginSpec& spec,
                                                    const std::map<std::string, std::string>& mapping) {
  std::map<std::string, std::string> out;
  for (const auto& c : spec.channels) out[c.role] = c.role;
  for (const auto& [role, channel] : mapping) {
    if (!out.count(role)) throw ConfigError(instance + ": channels." + role + ": not a channel role of this plugin");
    out[role] = channel;
  }
  return out;
}

std::string channel_for(const std::string& instance, const std::map<std::string, std::string>& channels,
                        const std::string& role) {
  auto it = channels.find(role);
  if (it == channels.end()) throw std::logic_error(instance + ": channel role '" + role + "' is not in its spec");
  return it->second;
}

// Counts outstanding work (queued tasks, pending solves, woken workers) so the end of a run can wait for quiet.
class WorkCounter {
 public:
  void add() {
    std::lock_guard lock(m_);
    ++n_;
  }
  void done() {
    std::lock_guard lock(m_);
    if (--n_ == 0) cv_.notify_all();
  }
  void wait_zero() {
    std::unique_lock lock(m_);
    cv_.wait(lock, [&] { return n_ == 0; });
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  long n_ = 0;
};

struct Task {
  std::function<void()> fn;
  std::function<void()> after;  // runs even when the plugin has failed (keyframe barriers depend on it)
  bool measurement = false;
  Clock::time_point due{};
  Timestamp stamp = 0;  // of the measurement
};

}  // namespace

struct Scheduler::Impl {
  struct Worker {
    std::string name;
    std::function<bool()> step;
    std::thread thread;
    std::mutex m;
    std::condition_variable cv;
    bool woken = false;
    bool stop = false;
  };

  struct Slot final : PluginContext {
    Impl& core;
    std::string name;
    std::shared_ptr<Plugin> plugin;
    std::map<std::string, std::string> channels;
    Diagnostics diag;
    std::vector<std::pair<std::string, Callback>> subscriptions;
    std::set<std::string> outputs;  // channels of the spec's output roles
    std::vector<std::unique_ptr<Worker>> workers;
    std::atomic<bool> failed{false};
    // The thread running one of this plugin's tasks: a keyframe it submits holds the plugin's measurements until
    // that keyframe's solve (a worker's keyframe does not hold the plugin's own thread).
    std::atomic<std::thread::id> task_thread{};
    // Threaded mode.
    std::deque<Task> queue;
    std::size_t queued_measurements = 0;
    std::optional<Timestamp> running_stamp;  // the measurement being handled
    // A keyframe this plugin created whose solve it has not seen yet: until it has, only events reach it, so its
    // next measurement meets the solved map. Touched only by the plugin's own thread.
    KeyframeId awaiting = 0;
    Clock::time_point awaiting_deadline{};
    std::mutex m;
    std::condition_variable cv, space;
    bool stop = false;
    std::thread thread;

    Slot(Impl& c, std::string n, std::shared_ptr<Plugin> p, std::map<std::string, std::string> ch)
        : core(c),
          name(std::move(n)),
          plugin(std::move(p)),
          channels(std::move(ch)),
          diag(name, c.timings, c.warnings) {}

    const std::string& instance_name() const override { return name; }
    std::string channel(const std::string& role) const override { return channel_for(name, channels, role); }
    void subscribe(const std::string& ch, Callback cb) override {
      if (core.running) throw std::logic_error(name + ": subscribe must be called from configure()");
      subscriptions.emplace_back(ch, std::move(cb));
    }
    std::function<void()> spawn_worker(const std::string& wname, std::function<bool()> step) override {
      return core.spawn_worker(*this, wname, std::move(step));
    }
    const FactorGraph& graph() const override { return core.graph; }
    void register_family(const std::string& family, const FamilyOptions& defaults) override {
      if (core.running) throw std::logic_error(name + ": register_family must be called from configure()");
      core.graph.register_family(family, defaults);
    }
    Transaction transaction() override { return core.graph.transaction(); }
    void submit(const Transaction& tx) override { core.submit(*this, tx); }
    void defer_answer(KeyframeId id) override { core.trigger.defer(id, name); }
    PoseGraph& pose_graph() override { return core.poses; }
    void report_frame_pose(Timestamp stamp, const Eigen::Isometry3d& T) override {
      core.recorder.report(name, stamp, T);
    }
    void request_global_optimization() override { core.request_global(); }
    void provide_pose_prediction(PosePredictor predictor) override { core.set_predictor(std::move(predictor)); }
    std::optional<Eigen::Isometry3d> predict_pose(Timestamp stamp) const override { return core.predict(stamp); }
    void publish(MeasurementPtr m) override {
      if (!m) throw std::invalid_argument(name + ": publish(nullptr)");
      if (!outputs.count(m->channel))
        throw std::logic_error(name + ": publish on channel '" + m->channel + "', which is not one of its outputs");
      core.dispatch(m, false, Clock::now());
    }
    Diagnostics& diagnostics() override { return diag; }
    const ChannelCalibration& calibration(const std::string& ch) const override {
      auto it = core.calibration.channels.find(ch);
      if (it == core.calibration.channels.end())
        throw std::out_of_range(name + ": no source reports a calibration for channel '" + ch + "'");
      return it->second;
    }
    const std::string& body_frame() const override { return core.calibration.body_frame; }
  };

  struct SourceSlot final : SourceContext {
    std::string name;
    std::shared_ptr<Source> source;
    std::map<std::string, std::string> channels;
    Diagnostics diag;
    MeasurementPtr head;
    bool exhausted = false;
    SourceSlot(Impl& c, std::string n, std::shared_ptr<Source> s, std::map<std::string, std::string> ch)
        : name(std::move(n)), source(std::move(s)), channels(std::move(ch)), diag(name, c.timings, c.warnings) {}
    const std::string& instance_name() const override { return name; }
    std::string channel(const std::string& role) const override { return channel_for(name, channels, role); }
    Diagnostics& diagnostics() override { return diag; }
    bool wanted(const std::string& ch) const override { return subscribed.count(ch) > 0; }
    std::set<std::string> subscribed;  // filled when the run starts
  };

  FactorGraph& graph;
  std::unique_ptr<PoseGraph> own_poses;
  PoseGraph& poses;
  GlobalOptimizer global_optimizer;
  SchedulerSettings settings;
  TimingTable timings;
  WarningLog warnings;
  TrajectoryRecorder recorder;
  Calibration calibration;  // merged from every source, keyed by channel name
  std::vector<std::unique_ptr<SourceSlot>> sources;
  std::vector<std::unique_ptr<Slot>> slots;
  RunStats stats;
  std::mutex stats_mutex;
  bool running = false;
  mutable std::mutex predictor_m;
  std::shared_ptr<const PosePredictor> predictor;

  // Deterministic mode: one queue for everything, drained in order.
  std::deque<std::pair<Slot*, Task>> inline_queue;
  bool local_pending = false, global_pending = false;

  // Threaded mode.
  WorkCounter work;
  std::mutex opt_m;
  std::condition_variable opt_cv;
  std::mutex lag_m;  // with lag_cv: a measurement was handled (threaded mode)
  std::condition_variable lag_cv;
  bool opt_stop = false;
  std::mutex solved_m;
  KeyframeId solved_through = 0;  // newest keyframe a finished local solve included
  std::thread local_thread, global_thread;
  // Asks for a local solve whenever every plugin has answered for the oldest keyframes still waiting.
  SolveTrigger trigger{[this] { request_local(); }};

  Impl(FactorGraph& g, SchedulerSettings s, PoseGraph* p)
      : graph(g),
        own_poses(p ? nullptr : std::make_unique<PoseGraph>()),
        poses(p ? *p : *own_poses),
        global_optimizer(graph, poses),
        settings(std::move(s)),
        recorder(g, settings.trajectory_from) {}

  bool threaded() const { return !settings.deterministic; }

  // ---- work posting ----
  void post(Slot& slot, Task task) {
    if (!threaded()) {
      inline_queue.emplace_back(&slot, std::move(task));
      return;
    }
    std::unique_lock lock(slot.m);
    if (task.measurement) {
      if (settings.rate > 0) {
        if (slot.queued_measurements >= settings.queue_capacity) {
          auto it = std::find_if(slot.queue.begin(), slot.queue.end(), [](const Task& t) { return t.measurement; });
          if (it != slot.queue.end()) {
            slot.queue.erase(it);
            --slot.queued_measurements;
            slot.diag.count("dropped");
            {
              std::lock_guard s(stats_mutex);
              ++stats.dropped;
            }
            work.done();
          }
        }
      } else {
        slot.space.wait(lock, [&] { return slot.queued_measurements < settings.queue_capacity || slot.stop; });
      }
      ++slot.queued_measurements;
    }
    work.add();
    slot.queue.push_back(std::move(task));
    slot.cv.notify_one();
  }

  void execute(Slot& slot, Task& task) {
    if (task.measurement && threaded() && settings.rate > 0) {
      const double late_s = std::chrono::duration<double>(Clock::now() - task.due).count();
      if (late_s > settings.late_threshold_s) {
        slot.diag.count("late");
        std::lock_guard s(stats_mutex);
        ++stats.late;
      }
    }
    if (!slot.failed) {
      slot.task_thread = std::this_thread::get_id();
      try {
        task.fn();
      } catch (const std::exception& e) {
        fail(slot, e.what());
      } catch (...) {
        fail(slot, "unknown exception");
      }
      slot.task_thread = std::thread::id{};
    }
    if (task.after) task.after();
  }

  void fail(Slot& slot, const std::string& what) {
    slot.failed = true;
    trigger.release(slot.name);  // a failed plugin answers for no keyframe
    slot.diag.set_health(Health::Failed, what);
    warnings.warn(slot.name + ".failed",
                  slot.name + ": plugin failed and is disabled for the rest of the run: " + what);
  }

  bool solved(KeyframeId id) {
    std::lock_guard lock(solved_m);
    return solved_through >= id;
  }

  // The next task for a slot, in order, except that a slot owed its keyframe's solve takes events first and its
  // measurements only once the solve's event has run (or scheduler.solve_wait has passed). False: stop.
  bool next_task(Slot& slot, Task& task) {
    std::unique_lock lock(slot.m);
    for (;;) {
      auto it = slot.queue.begin();
      if (slot.awaiting) {
        it = std::find_if(slot.queue.begin(), slot.queue.end(), [](const Task& t) { return !t.measurement; });
        if (it == slot.queue.end()) {
          const bool done = solved(slot.awaiting);  // its event, if any, was queued before this turned true
          const bool late = Clock::now() >= slot.awaiting_deadline;
          if (done || late || slot.stop) {
            if (!done && late) slot.diag.count("solve_wait_timeouts");
            slot.awaiting = 0;
            continue;
          }
          slot.cv.wait_until(lock, slot.awaiting_deadline);
          continue;
        }
      }
      if (it == slot.queue.end()) {
        if (slot.stop) return false;
        slot.cv.wait(lock);
        continue;
      }
      task = std::move(*it);
      slot.queue.erase(it);
      if (task.measurement) {
        --slot.queued_measurements;
        slot.running_stamp = task.stamp;
        slot.space.notify_all();
      }
      return true;
    }
  }

  void plugin_loop(Slot& slot) {
    Task task;
    while (next_task(slot, task)) {
      execute(slot, task);
      if (task.measurement) {
        {
          std::lock_guard lock(slot.m);
          slot.running_stamp.reset();
        }
        std::lock_guard lag_lock(lag_m);
        lag_cv.notify_all();
      }
      work.done();
    }
  }

  // ---- workers ----
  std::function<void()> spawn_worker(Slot& slot, const std::string& name, std::function<bool()> step) {
    if (running) throw std::logic_error(slot.name + ": spawn_worker must be called from configure()");
    auto w = std::make_unique<Worker>();
    w->name = slot.name + "/" + name;
    w->step = std::move(step);
    Worker* raw = w.get();
    slot.workers.push_back(std::move(w));
    return [this, raw] {
      std::lock_guard lock(raw->m);
      if (!raw->woken) {
        raw->woken = true;
        if (threaded()) work.add();
      }
      raw->cv.notify_one();
    };
  }

  void run_worker_steps(Slot& slot, Worker& w) {
    try {
      while (w.step()) {
      }
    } catch (const std::exception& e) {
      fail(slot, std::string("worker ") + w.name + ": " + e.what());
    }
  }

  void worker_loop(Slot& slot, Worker& w) {
    for (;;) {
      {
        std::unique_lock lock(w.m);
        w.cv.wait(lock, [&] { return w.woken || w.stop; });
        if (!w.woken) return;
        w.woken = false;
      }
      if (!slot.failed) run_worker_steps(slot, w);
      work.done();
    }
  }

  void set_predictor(PosePredictor p) {
    auto next = p ? std::make_shared<const PosePredictor>(std::move(p)) : nullptr;
    std::lock_guard lock(predictor_m);
    predictor = std::move(next);
  }

  std::optional<Eigen::Isometry3d> predict(Timestamp stamp) const {
    std::shared_ptr<const PosePredictor> p;
    {
      std::lock_guard lock(predictor_m);
      p = predictor;
    }
    // Called outside the lock: the provider takes its own, and may be the caller's own plugin.
    return p ? (*p)(stamp) : std::nullopt;
  }

  // As fast as possible, a fast plugin would run seconds of data ahead of a slow one, and events between them
  // (keyframes, the scan centred on one) would meet out of order. Measurements are held back until every plugin
  // has handled all those older than `stamp` − max_lag.
  void hold_within_lag(Timestamp stamp) {
    const Timestamp horizon = stamp - from_seconds(settings.max_lag_s);
    const auto caught_up = [&] {
      for (auto& slot : slots) {
        std::lock_guard lock(slot->m);
        if (slot->running_stamp && *slot->running_stamp < horizon) return false;
        for (const Task& t : slot->queue)
          if (t.measurement) {
            if (t.stamp < horizon) return false;
            break;  // queued in stamp order
          }
      }
      return true;
    };
    std::unique_lock lock(lag_m);
    lag_cv.wait(lock, caught_up);  // notified whenever a plugin finishes a measurement
  }

  // Queues m for every subscriber of its channel. Source measurements count against the queue capacity;
  // plugin outputs do not, so two plugins publishing to each other can never block one another.
  void dispatch(const MeasurementPtr& m, bool from_source, Clock::time_point due) {
    for (auto& slot : slots) {
      for (const auto& [sub_ch, cb] : slot->subscriptions) {
        if (sub_ch != m->channel) continue;
        Slot* target = slot.get();
        const PluginContext::Callback* callback = &cb;
        post(*target, Task{[target, callback, m] {
                             const auto t0 = Clock::now();
                             (*callback)(*m);
                             target->core.timings.record(target->name + "." + m->channel, ms_since(t0));
                           },
                           {},
                           from_source,
                           due,
                           m->stamp});
      }
    }
  }

  // ---- keyframes and optimization ----
  void submit(Slot& from, const Transaction& tx) {
    graph.apply(tx);  // throws before changing anything
    for (KeyframeId k : tx.answers()) trigger.answered(k, from.name);
    for (const KeyframeState& s : tx.keyframes()) keyframe_added(from, s);
  }

  // Every other plugin hears of the keyframe and owes an answer to its solve (solve_trigger.hpp). The creator's
  // factors came with it, and the creator's measurements wait for that solve.
  void keyframe_added(Slot& creator, const KeyframeState& s) {
    global_optimizer.keyframe_added(s.id, s);
    {
      std::lock_guard lock(stats_mutex);
      ++stats.keyframes;
    }
    if (creator.task_thread.load() == std::this_thread::get_id()) {
      creator.awaiting = s.id;
      creator.awaiting_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                     std::chrono::duration<double>(settings.solve_wait_s));
    }
    std::vector<SolveTrigger::Owner> owed;
    for (auto& slot : slots)
      if (slot.get() != &creator && !slot->failed) owed.push_back(slot->name);
    trigger.open(s.id, s.stamp, owed);
    if (threaded()) {  // the local optimizer's thread waits for the earliest owed answer's deadline
      std::lock_guard lock(opt_m);
      opt_cv.notify_all();
    }
    const KeyframeEvent ev{s.id, s.stamp, creator.name};
    for (auto& slot : slots) {
      Slot* target = slot.get();
      std::function<void()> after;
      if (target != &creator) after = [this, target, id = s.id] { trigger.handled(id, target->name); };
      post(*target, Task{[target, ev] { target->plugin->on_keyframe(ev); }, after, false, {}});
    }
  }

  void request_local() {
    if (!threaded()) {
      local_pending = true;
      return;
    }
    std::lock_guard lock(opt_m);
    if (!local_pending) {
      local_pending = true;
      work.add();
    }
    opt_cv.notify_all();
  }

  void request_global() {
    if (!threaded()) {
      global_pending = true;
      return;
    }
    std::lock_guard lock(opt_m);
    if (!global_pending) {
      global_pending = true;
      work.add();
    }
    opt_cv.notify_all();
  }

  void optimize(bool global) {
    // Factors added to the window since its last solve (a fix matched at the end of a run) count first.
    if (global) optimize(false);
    const auto start = Clock::now();
    // Keyframes whose answers were all in when the solve started are in it, whatever it reports.
    const KeyframeId ready = global ? 0 : trigger.ready_through();
    SolveReport report = global ? global_optimizer.solve() : graph.solve_local();
    if (!global) global_optimizer.window_solved(report);
    const KeyframeId through =
        std::max(ready, global || report.free_keyframes.empty() ? KeyframeId{0} : report.free_keyframes.back());
    if (report.ran) {
      timings.record(global ? "core.global_optimization" : "core.local_optimization", ms_since(start));
      {
        std::lock_guard s(stats_mutex);
        ++(global ? stats.global_solves : stats.local_solves);
      }
      OptimizationEvent ev{global, std::move(report)};
      for (auto& s : slots) {
        Slot* target = s.get();
        post(*target, Task{[target, ev] { target->plugin->on_optimized(ev); }, {}, false, {}});
      }
    }
    // After the events are queued: a slot that sees its keyframe solved finds the event in its queue.
    if (through) {
      {
        std::lock_guard lock(solved_m);
        solved_through = std::max(solved_through, through);
      }
      for (auto& s : slots) {
        std::lock_guard lock(s->m);
        s->cv.notify_all();
      }
    }
  }

  void optimizer_loop(bool global) {
    bool& pending = global ? global_pending : local_pending;
    for (;;) {
      {
        std::unique_lock lock(opt_m);
        for (;;) {
          if (pending || opt_stop) break;
          if (global) {
            opt_cv.wait(lock);
            continue;
          }
          // An answer owed past scheduler.solve_wait expires (its plugin is slow or its sensor silent), which
          // may make a keyframe ready: expire_wall requests the solve itself, so drop the lock for it.
          const auto deadline = trigger.next_wall_deadline(settings.solve_wait_s);
          if (deadline == Clock::time_point::max()) {
            opt_cv.wait(lock);
          } else if (opt_cv.wait_until(lock, deadline) == std::cv_status::timeout) {
            lock.unlock();
            expire_owed(trigger.expire_wall(Clock::now(), settings.solve_wait_s));
            lock.lock();
          }
        }
        if (!pending) return;
        pending = false;
      }
      optimize(global);
      work.done();
    }
  }

  void expire_owed(const std::vector<SolveTrigger::Owner>& owners) {
    for (const auto& who : owners)
      for (auto& slot : slots)
        if (slot->name == who) {
          slot->diag.count("answer_timeouts");
          warnings.warn(who + ".answer_timeout", who + ": its factors for a keyframe did not come within scheduler.solve_wait; "
                                                       "the keyframe was solved without them");
        }
  }

  // Deterministic mode: tasks first, in the order they were posted, then woken workers, then solves, until
  // nothing is left. A plugin waiting for its keyframe's solve takes only events meanwhile; its measurements
  // stay queued until the solve, which may wait for measurements of other plugins still to come.
  void drain() {
    for (;;) {
      auto runnable = std::find_if(inline_queue.begin(), inline_queue.end(), [&](const auto& entry) {
        Slot& slot = *entry.first;
        if (slot.awaiting && solved(slot.awaiting)) slot.awaiting = 0;
        return !entry.second.measurement || !slot.awaiting;
      });
      if (runnable != inline_queue.end()) {
        auto [slot, task] = std::move(*runnable);
        inline_queue.erase(runnable);
        execute(*slot, task);
        continue;
      }
      bool worked = false;
      for (auto& s : slots)
        for (auto& w : s->workers)
          if (w->woken) {
            w->woken = false;
            if (!s->failed) run_worker_steps(*s, *w);
            worked = true;
          }
      if (worked) continue;
      if (local_pending) {
        local_pending = false;
        optimize(false);
        continue;
      }
      if (global_pending) {
        global_pending = false;
        optimize(true);
        continue;
      }
      return;
    }
  }

  void quiesce() {
    if (threaded()) {
      work.wait_zero();
    } else {
      drain();
    }
  }

  void start_threads() {
    if (!threaded()) return;
    for (auto& s : slots) {
      Slot* slot = s.get();
      slot->thread = std::thread([this, slot] { plugin_loop(*slot); });
      name_thread(slot->thread, slot->name);
      for (auto& w : slot->workers) {
        Worker* worker = w.get();
        worker->thread = std::thread([this, slot, worker] { worker_loop(*slot, *worker); });
        name_thread(worker->thread, worker->name);
      }
    }
    local_thread = std::thread([this] { optimizer_loop(false); });
    name_thread(local_thread, "lvio-local-opt");
    global_thread = std::thread([this] { optimizer_loop(true); });
    name_thread(global_thread, "lvio-global-opt");
  }

  void stop_threads() {
    if (!threaded()) return;
    {
      std::lock_guard lock(opt_m);
      opt_stop = true;
      opt_cv.notify_all();
    }
    if (local_thread.joinable()) local_thread.join();
    if (global_thread.joinable()) global_thread.join();
    for (auto& s : slots) {
      {
        std::lock_guard lock(s->m);
        s->stop = true;
        s->cv.notify_all();
        s->space.notify_all();
      }
      if (s->thread.joinable()) s->thread.join();
      for (auto& w : s->workers) {
        {
          std::lock_guard lock(w->m);
          w->stop = true;
          w->cv.notify_all();
        }
        if (w->thread.joinable()) w->thread.join();
      }
    }
  }

  // ---- the stream ----
  SourceSlot* earliest() {
    SourceSlot* best = nullptr;
    for (auto& s : sources) {
      if (!s->head && !s->exhausted) {
        try {
          s->head = s->source->next();
        } catch (const std::exception& e) {
          s->diag.set_health(Health::Failed, e.what());
          warnings.warn(s->name + ".failed", s->name + ": source failed, its channels end here: " + e.what());
        }
        if (!s->head) s->exhausted = true;
      }
      if (s->head && (!best || s->head->stamp < best->head->stamp)) best = s.get();
    }
    return best;
  }

  void check_channels() {
    std::set<std::string> published;
    for (auto& s : sources)
      for (const auto& [role, ch] : s->channels) published.insert(ch);
    for (auto& slot : slots) published.insert(slot->outputs.begin(), slot->outputs.end());
    for (auto& slot : slots) {
      for (const auto& [ch, cb] : slot->subscriptions) {
        if (published.count(ch)) continue;
        std::string list;
        for (const auto& p : published) list += (list.empty() ? "" : ", ") + p;
        throw ConfigError("plugins." + slot->name + ": subscribes to channel '" + ch +
                          "', which no source publishes (published: " + (list.empty() ? "none" : list) + ")");
      }
    }
  }

  RunStats run(const Progress& progress) {
    if (running) throw std::logic_error("Scheduler::run called twice");
    check_channels();
    std::set<std::string> subscribed;
    for (auto& slot : slots)
      for (const auto& [ch, cb] : slot->subscriptions) subscribed.insert(ch);
    for (auto& s : sources) s->subscribed = subscribed;
    running = true;
    StreamMonitor monitor(settings.silence_timeout_s);
    const auto wall_start = Clock::now();
    start_threads();

    bool first = true;
    Timestamp stamp0 = 0;
    while (SourceSlot* src = earliest()) {
      MeasurementPtr m = std::move(src->head);
      src->head = nullptr;
      const std::string& ch = m->channel;
      const auto verdict = monitor.observe(ch, m->stamp);
      if (verdict != StreamMonitor::Verdict::Accept) {
        ++stats.rejected;
        const bool back = verdict == StreamMonitor::Verdict::BackInTime;
        warnings.warn("stream." + ch + (back ? ".back_in_time" : ".duplicate"),
                      fmt::format("channel '{}': {} at t={:.6f} s (last {:.6f} s); dropped", ch,
                                  back ? "stamp jumps back in time" : "duplicate stamp", to_seconds(m->stamp),
                                  to_seconds(monitor.last_stamp(ch))));
        continue;
      }
      if (const std::string bad = validate_measurement(*m); !bad.empty()) {
        ++stats.rejected;
        warnings.warn("stream." + ch + ".invalid",
                      fmt::format("channel '{}': {} at t={:.6f} s; dropped", ch, bad, to_seconds(m->stamp)));
        continue;
      }
      if (monitor.resumed(ch)) spdlog::info("channel '{}' resumed at t={:.6f} s", ch, to_seconds(m->stamp));
      for (const auto& silent : monitor.newly_silent(m->stamp))
        warnings.warn("stream." + silent + ".silent",
                      fmt::format("channel '{}' silent since t={:.6f} s (now t={:.6f} s); going on without it", silent,
                                  to_seconds(monitor.last_stamp(silent)), to_seconds(m->stamp)));
      if (first) {
        stamp0 = m->stamp;
        stats.first_stamp = m->stamp;
        first = false;
      }
      stats.last_stamp = m->stamp;

      Clock::time_point due = Clock::now();
      if (threaded() && settings.rate > 0) {
        due = wall_start + std::chrono::nanoseconds(
                               static_cast<std::int64_t>(static_cast<double>(m->stamp - stamp0) / settings.rate));
        std::this_thread::sleep_until(due);
      }
      ++stats.measurements;
      if (!threaded()) expire_owed(trigger.expire_data(m->stamp, settings.solve_wait_s));
      if (threaded() && settings.rate == 0 && settings.max_lag_s > 0) hold_within_lag(m->stamp);
      dispatch(m, true, due);
      if (!threaded()) drain();
      if (progress) progress(recorder.frame_count(), m->stamp);
    }

    quiesce();
    trigger.close();  // the stream has ended: no answer still owed can come
    quiesce();
    for (auto& slot : slots) {
      Slot* target = slot.get();
      post(*target, Task{[target] { target->plugin->on_finish(); }, {}, false, {}});
    }
    quiesce();
    stop_threads();

    stats.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
    const double span = to_seconds(stats.last_stamp - stats.first_stamp);
    stats.realtime_factor = stats.wall_s > 0 ? span / stats.wall_s : 0;
    stats.trajectory = recorder.trajectory();
    stats.frames = stats.trajectory.size();
    return stats;
  }
};

Scheduler::Scheduler(FactorGraph& graph, SchedulerSettings settings, PoseGraph* poses)
    : impl_(std::make_unique<Impl>(graph, std::move(settings), poses)) {
  if (impl_->settings.queue_capacity < 1) throw ConfigError("scheduler.queue_capacity must be >= 1");
  if (impl_->settings.rate < 0) throw ConfigError("scheduler rate must be >= 0");
}

Scheduler::~Scheduler() {
  impl_->stop_threads();
  // Plugins go first: their destructors may still talk to the graph and the diagnostics.
  impl_->slots.clear();
  impl_->sources.clear();
}

void Scheduler::add_source(const std::string& instance, std::shared_ptr<Source> source, const PluginSpec& spec,
                           const Params& params, const std::map<std::string, std::string>& channels) {
  auto slot = std::make_unique<Impl::SourceSlot>(*impl_, instance, std::move(source),
                                                 resolve_channels(instance, spec, channels));
  slot->source->configure(*slot, params);
  const Calibration c = slot->source->calibration();
  if (!c.body_frame.empty()) impl_->calibration.body_frame = c.body_frame;
  for (const auto& [role, cal] : c.channels)
    impl_->calibration.channels[channel_for(instance, slot->channels, role)] = cal;
  impl_->sources.push_back(std::move(slot));
}

void Scheduler::add_plugin(const std::string& instance, std::shared_ptr<Plugin> plugin, const PluginSpec& spec,
                           const Params& params, const std::map<std::string, std::string>& channels) {
  auto slot =
      std::make_unique<Impl::Slot>(*impl_, instance, std::move(plugin), resolve_channels(instance, spec, channels));
  for (const auto& c : spec.channels)
    if (c.output) slot->outputs.insert(slot->channels.at(c.role));
  slot->plugin->configure(*slot, params);
  impl_->slots.push_back(std::move(slot));
}

RunStats Scheduler::run(const Progress& progress) { return impl_->run(progress); }

std::optional<std::size_t> Scheduler::expected_frames() const {
  for (const auto& s : impl_->sources)
    if (auto n = s->source->frame_count()) return n;
  return std::nullopt;
}

std::vector<StampedPose> Scheduler::ground_truth() const {
  for (const auto& s : impl_->sources) {
    auto gt = s->source->ground_truth();
    if (!gt.empty()) return gt;
  }
  return {};
}

const TimingTable& Scheduler::timings() const { return impl_->timings; }
const WarningLog& Scheduler::warnings() const { return impl_->warnings; }
const SchedulerSettings& Scheduler::settings() const { return impl_->settings; }

std::vector<const Diagnostics*> Scheduler::diagnostics() const {
  std::vector<const Diagnostics*> out;
  for (const auto& s : impl_->sources) out.push_back(&s->diag);
  for (const auto& s : impl_->slots) out.push_back(&s->diag);
  return out;
}

}  // namespace lvio
