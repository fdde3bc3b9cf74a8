#pragma once
// How the plugins' tasks, their workers and the solves run, behind one interface: inline on the dispatching
// thread in a fixed order (deterministic runs, bit-identical), or each plugin, worker and optimizer on a thread of
// its own (threaded runs). Both hold a plugin that made a keyframe to events only until that keyframe's solve
// (PluginSlot::awaiting), so a tracker always tracks against its keyframe's solved map and no plugin knows which
// executor runs it. Both let the solve trigger's owed answers expire after scheduler.solve_wait: of data time
// inline (every run expires the same ones), of wall time threaded.
#include <functional>
#include <memory>
#include <vector>

#include "lvio/host/scheduler.hpp"
#include "plugin_slot.hpp"
#include "solve_trigger.hpp"

namespace lvio {

class Executor {
 public:
  // What the executor runs besides the plugins' tasks: a solve (global or local), and a report of the answers
  // that expired.
  struct Work {
    std::function<void(bool global)> optimize;
    std::function<void(const std::vector<SolveTrigger::Owner>&)> expired;
  };
  virtual ~Executor() = default;

  virtual void start(const std::vector<PluginSlot*>& slots) = 0;
  // Before a measurement from the stream is dispatched: its playback time (threaded, --rate R: after sleeping
  // until then), once the executor lets it go.
  virtual Clock::time_point pace(Timestamp stamp) = 0;
  virtual void post(PluginSlot& slot, Task task) = 0;
  virtual std::function<void()> wake_function(Worker& worker) = 0;
  virtual void request_solve(bool global) = 0;
  // From the creator's task: its measurements wait for keyframe `id`'s solve.
  virtual void hold(PluginSlot& creator, KeyframeId id) = 0;
  // A local solve included every keyframe up to `through`; its events are posted already.
  virtual void solved(KeyframeId through) = 0;
  // Returns once `slot` has handled every measurement stamped up to `stamp` that was posted to it (threaded: waits,
  // at most solve_wait; inline: at once, since tasks run in stamp order). A pose prediction asked for `stamp` then
  // sees what its provider would have seen in a deterministic run, not a provider that lags behind.
  virtual void wait_handled(PluginSlot& slot, Timestamp stamp) = 0;
  // After a measurement from the stream was posted.
  virtual void dispatched() = 0;
  // Runs until nothing is pending (the held measurements of a plugin whose keyframe waits for an answer aside).
  virtual void quiesce() = 0;
  virtual void stop() = 0;
  virtual std::int64_t dropped() const { return 0; }  // real-time playback: measurements a plugin could not keep up with
  virtual std::int64_t late() const { return 0; }     // real-time playback: handled past the late threshold
};

std::unique_ptr<Executor> make_inline_executor(const SchedulerSettings& settings, SolveTrigger& trigger,
                                               Executor::Work work);
std::unique_ptr<Executor> make_threaded_executor(const SchedulerSettings& settings, SolveTrigger& trigger,
                                                 Executor::Work work);

}  // namespace lvio
