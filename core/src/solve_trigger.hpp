#pragma once
// When a keyframe's local solve may run: once every plugin has answered for it. The creator's factors come in the
// transaction that makes the keyframe; every other plugin answers when its keyframe event returns, unless it said
// during the event that it answers later (the lidar waits for the sweep centred on the keyframe), and then with a
// transaction that answers the keyframe. Keyframes become ready oldest first: a newer keyframe whose answers are
// all in does not let a solve run while an older one still waits for some.
//
// An answer that never comes (a sensor gone silent, a plugin that failed) must not stall the run, so an owed answer
// expires. The executor says when: after scheduler.solve_wait of data time in deterministic runs (the same in every
// run), of wall time in threaded ones. Thread-safe; `on_ready` runs outside the lock.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "lvio/keyframe_state.hpp"

namespace lvio {

class SolveTrigger {
 public:
  using Clock = std::chrono::steady_clock;
  using Owner = std::string;  // a plugin instance
  // Called when the ready frontier moves: a local solve should run.
  explicit SolveTrigger(std::function<void()> on_ready);

  // Keyframe `id` exists now; its solve waits for the answers of `owed`.
  void open(KeyframeId id, Timestamp stamp, const std::vector<Owner>& owed);
  void defer(KeyframeId id, const Owner& who);     // during its event: `who` answers later
  void handled(KeyframeId id, const Owner& who);   // `who`'s keyframe event returned
  void answered(KeyframeId id, const Owner& who);  // a transaction of `who` answering `id` was applied
  void release(const Owner& who);                  // `who` owes nothing any more (it failed)
  void close();                                    // the end of the stream: nothing is owed, now or later

  // Owed answers of keyframes older than `stamp` − `wait` (data time) or opened before `now` − `wait` (wall time)
  // expire; returns who let each expire, one entry per expired answer.
  std::vector<Owner> expire_data(Timestamp stamp, double wait_s);
  std::vector<Owner> expire_wall(Clock::time_point now, double wait_s);
  // When the oldest owed answer expires in wall time; max() when none is owed.
  Clock::time_point next_wall_deadline(double wait_s) const;

  // The newest keyframe whose answers, and those of every older keyframe, are all in (0: none yet).
  KeyframeId ready_through() const;

 private:
  enum class Answer { Pending, Deferred, Done };
  struct Open {
    Timestamp stamp = 0;
    Clock::time_point opened{};
    std::map<Owner, Answer> answers;
  };
  // Marks every owed answer of the open keyframes `due` accepts as expired; who owed them.
  std::vector<Owner> expire(const std::function<bool(const Open&)>& due);
  // Drops keyframes from the front whose answers are all in; true when the frontier moved. Lock held.
  bool advance();
  void notify(bool moved);

  std::function<void()> on_ready_;
  mutable std::mutex m_;
  std::map<KeyframeId, Open> open_;
  KeyframeId ready_through_ = 0;
  bool closed_ = false;
};

}  // namespace lvio
