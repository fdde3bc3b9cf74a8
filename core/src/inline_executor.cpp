// The deterministic executor: everything on the dispatching thread, in one fixed order. After each measurement
// from the stream: the queued tasks in the order they were posted, then woken workers, then a pending local solve,
// then a pending global one, until nothing is left. A plugin waiting for its keyframe's solve takes only events
// meanwhile; its measurements stay queued until the solve, which may wait for measurements of other plugins still
// to come (the sweep centred on the keyframe), so the dispatcher goes on feeding those.
#include <algorithm>
#include <deque>
#include <utility>

#include "executor.hpp"

namespace lvio {
namespace {

class InlineExecutor final : public Executor {
 public:
  InlineExecutor(const SchedulerSettings& settings, SolveTrigger& trigger, Work work)
      : settings_(settings), trigger_(trigger), work_(std::move(work)) {}

  void start(const std::vector<PluginSlot*>& slots) override { slots_ = slots; }

  Clock::time_point pace(Timestamp stamp) override {
    work_.expired(trigger_.expire_data(stamp, settings_.solve_wait_s));
    return Clock::now();
  }

  void post(PluginSlot& slot, Task task) override { queue_.emplace_back(&slot, std::move(task)); }
  void wait_handled(PluginSlot&, Timestamp) override {}

  std::function<void()> wake_function(Worker& worker) override {
    return [&worker] { worker.woken = true; };
  }

  void request_solve(bool global) override { (global ? global_pending_ : local_pending_) = true; }
  void hold(PluginSlot& creator, KeyframeId id) override { creator.awaiting = id; }
  void solved(KeyframeId through) override { solved_through_ = std::max(solved_through_, through); }
  void dispatched() override { drain(); }
  void quiesce() override { drain(); }
  void stop() override {}

 private:
  void drain() {
    for (;;) {
      auto runnable = std::find_if(queue_.begin(), queue_.end(), [&](const auto& entry) {
        PluginSlot& slot = *entry.first;
        if (slot.awaiting && solved_through_ >= slot.awaiting) slot.awaiting = 0;
        return !entry.second.measurement || !slot.awaiting;
      });
      if (runnable != queue_.end()) {
        auto [slot, task] = std::move(*runnable);
        queue_.erase(runnable);
        slot->run(task);
        continue;
      }
      bool worked = false;
      for (PluginSlot* s : slots_)
        for (auto& w : s->workers())
          if (w->woken) {
            w->woken = false;
            s->run_worker(*w);
            worked = true;
          }
      if (worked) continue;
      if (std::exchange(local_pending_, false)) {
        work_.optimize(false);
        continue;
      }
      if (std::exchange(global_pending_, false)) {
        work_.optimize(true);
        continue;
      }
      return;
    }
  }

  const SchedulerSettings& settings_;
  SolveTrigger& trigger_;
  Work work_;
  std::vector<PluginSlot*> slots_;
  std::deque<std::pair<PluginSlot*, Task>> queue_;
  bool local_pending_ = false, global_pending_ = false;
  KeyframeId solved_through_ = 0;
};

}  // namespace

std::unique_ptr<Executor> make_inline_executor(const SchedulerSettings& settings, SolveTrigger& trigger,
                                               Executor::Work work) {
  return std::make_unique<InlineExecutor>(settings, trigger, std::move(work));
}

}  // namespace lvio
