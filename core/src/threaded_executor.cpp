// The threaded executor: a thread per plugin running its tasks in order, a thread per worker, and one optimizer
// thread each for the local and the global solve; solve requests that come while one runs are coalesced. A plugin
// that made a keyframe takes only events until that keyframe's solve, or until scheduler.solve_wait has passed.
// The local optimizer's thread also lets the solve trigger's owed answers expire in wall time. A work counter
// (tasks queued, workers woken, solves pending) lets the end of a run wait until everything is done.
#include <pthread.h>

#include <algorithm>
#include <condition_variable>
#include <mutex>

#include "executor.hpp"
#include "pacing.hpp"

namespace lvio {
namespace {

void name_thread(std::thread& t, const std::string& name) {
  pthread_setname_np(t.native_handle(), name.substr(0, 15).c_str());
}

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

class ThreadedExecutor final : public Executor {
 public:
  ThreadedExecutor(const SchedulerSettings& settings, SolveTrigger& trigger, Work work)
      : settings_(settings), trigger_(trigger), work_(std::move(work)), pacing_(settings) {}
  ~ThreadedExecutor() override { stop(); }

  void start(const std::vector<PluginSlot*>& slots) override {
    slots_ = slots;
    for (PluginSlot* slot : slots_) {
      slot->thread = std::thread([this, slot] { plugin_loop(*slot); });
      name_thread(slot->thread, slot->instance_name());
      for (auto& w : slot->workers()) {
        Worker* worker = w.get();
        worker->thread = std::thread([this, slot, worker] { worker_loop(*slot, *worker); });
        name_thread(worker->thread, worker->name);
      }
    }
    local_thread_ = std::thread([this] { optimizer_loop(false); });
    name_thread(local_thread_, "lvio-local-opt");
    global_thread_ = std::thread([this] { optimizer_loop(true); });
    name_thread(global_thread_, "lvio-global-opt");
  }

  Clock::time_point pace(Timestamp stamp) override { return pacing_.pace(stamp, slots_); }

  void post(PluginSlot& slot, Task task) override {
    std::unique_lock lock(slot.m);
    if (task.measurement) {
      if (pacing_.make_room(slot, lock)) {
        slot.diag().count("dropped");
        ++dropped_;
        work_count_.done();
        slot.handled.notify_all();  // a prediction waiting for the dropped measurement waits no more
      }
      ++slot.queued_measurements;
    }
    work_count_.add();
    slot.queue.push_back(std::move(task));
    slot.cv.notify_one();
  }

  std::function<void()> wake_function(Worker& worker) override {
    return [this, &worker] {
      std::lock_guard lock(worker.m);
      if (!worker.woken) {
        worker.woken = true;
        work_count_.add();
      }
      worker.cv.notify_one();
    };
  }

  void request_solve(bool global) override {
    std::lock_guard lock(opt_m_);
    bool& pending = global ? global_pending_ : local_pending_;
    if (!pending) {
      pending = true;
      work_count_.add();
    }
    opt_cv_.notify_all();
  }

  void hold(PluginSlot& creator, KeyframeId id) override {
    creator.awaiting = id;
    creator.awaiting_deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(settings_.solve_wait_s));
    // The local optimizer's thread waits for the earliest owed answer's deadline, which this keyframe may set.
    std::lock_guard lock(opt_m_);
    opt_cv_.notify_all();
  }

  void solved(KeyframeId through) override {
    {
      std::lock_guard lock(solved_m_);
      solved_through_ = std::max(solved_through_, through);
    }
    for (PluginSlot* s : slots_) {
      std::lock_guard lock(s->m);
      s->cv.notify_all();
    }
  }

  void dispatched() override {}
  void quiesce() override { work_count_.wait_zero(); }

  void stop() override {
    {
      std::lock_guard lock(opt_m_);
      opt_stop_ = true;
      opt_cv_.notify_all();
    }
    if (local_thread_.joinable()) local_thread_.join();
    if (global_thread_.joinable()) global_thread_.join();
    for (PluginSlot* s : slots_) {
      {
        std::lock_guard lock(s->m);
        s->stop = true;
        s->cv.notify_all();
        s->space.notify_all();
        s->handled.notify_all();
      }
      if (s->thread.joinable()) s->thread.join();
      for (auto& w : s->workers()) {
        {
          std::lock_guard lock(w->m);
          w->stop = true;
          w->cv.notify_all();
        }
        if (w->thread.joinable()) w->thread.join();
      }
    }
    slots_.clear();  // stopped for good: the slots may go now
  }

  void wait_handled(PluginSlot& slot, Timestamp stamp) override {
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(settings_.solve_wait_s));
    std::unique_lock lock(slot.m);
    const auto behind = [&] {
      if (slot.stop || slot.failed()) return false;
      if (slot.running_stamp && *slot.running_stamp <= stamp) return true;
      const auto first = std::find_if(slot.queue.begin(), slot.queue.end(), [](const Task& t) { return t.measurement; });
      return first != slot.queue.end() && first->stamp <= stamp;  // measurements are queued in stamp order
    };
    if (!slot.handled.wait_until(lock, deadline, [&] { return !behind(); })) slot.diag().count("prediction_wait_timeouts");
  }

  std::int64_t dropped() const override { return dropped_; }
  std::int64_t late() const override { return late_; }

 private:
  bool is_solved(KeyframeId id) {
    std::lock_guard lock(solved_m_);
    return solved_through_ >= id;
  }

  // The next task for a slot, in order, except that a slot holding for its keyframe's solve takes events first and
  // its measurements only once the solve's event has run (or solve_wait has passed). False: stop.
  bool next_task(PluginSlot& slot, Task& task) {
    std::unique_lock lock(slot.m);
    for (;;) {
      auto it = slot.queue.begin();
      if (slot.awaiting) {
        it = std::find_if(slot.queue.begin(), slot.queue.end(), [](const Task& t) { return !t.measurement; });
        if (it == slot.queue.end()) {
          const bool done = is_solved(slot.awaiting);  // its event, if any, was queued before this turned true
          const bool timed_out = Clock::now() >= slot.awaiting_deadline;
          if (done || timed_out || slot.stop) {
            if (!done && timed_out) slot.diag().count("solve_wait_timeouts");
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

  void plugin_loop(PluginSlot& slot) {
    Task task;
    while (next_task(slot, task)) {
      if (pacing_.late(task)) {
        slot.diag().count("late");
        ++late_;
      }
      slot.run(task);
      if (task.measurement) {
        {
          std::lock_guard lock(slot.m);
          slot.running_stamp.reset();
        }
        slot.handled.notify_all();
        pacing_.handled();
      }
      work_count_.done();
    }
  }

  void worker_loop(PluginSlot& slot, Worker& w) {
    for (;;) {
      {
        std::unique_lock lock(w.m);
        w.cv.wait(lock, [&] { return w.woken || w.stop; });
        if (!w.woken) return;
        w.woken = false;
      }
      slot.run_worker(w);
      work_count_.done();
    }
  }

  void optimizer_loop(bool global) {
    bool& pending = global ? global_pending_ : local_pending_;
    for (;;) {
      {
        std::unique_lock lock(opt_m_);
        while (!pending && !opt_stop_) {
          const auto deadline =
              global ? Clock::time_point::max() : trigger_.next_wall_deadline(settings_.solve_wait_s);
          if (deadline == Clock::time_point::max()) {
            opt_cv_.wait(lock);
          } else if (opt_cv_.wait_until(lock, deadline) == std::cv_status::timeout) {
            // An expired answer may make a keyframe ready, which requests the solve: not under the lock.
            lock.unlock();
            work_.expired(trigger_.expire_wall(Clock::now(), settings_.solve_wait_s));
            lock.lock();
          }
        }
        if (!pending) return;
        pending = false;
      }
      work_.optimize(global);
      work_count_.done();
    }
  }

  const SchedulerSettings& settings_;
  SolveTrigger& trigger_;
  Work work_;
  Pacing pacing_;
  std::vector<PluginSlot*> slots_;
  WorkCounter work_count_;
  std::mutex opt_m_;
  std::condition_variable opt_cv_;
  bool opt_stop_ = false;
  bool local_pending_ = false, global_pending_ = false;
  std::mutex solved_m_;
  KeyframeId solved_through_ = 0;  // newest keyframe a finished local solve included
  std::thread local_thread_, global_thread_;
  std::atomic<std::int64_t> dropped_{0}, late_{0};
};

}  // namespace

std::unique_ptr<Executor> make_threaded_executor(const SchedulerSettings& settings, SolveTrigger& trigger,
                                                 Executor::Work work) {
  return std::make_unique<ThreadedExecutor>(settings, trigger, std::move(work));
}

}  // namespace lvio
