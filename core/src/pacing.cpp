#include "pacing.hpp"

#include <algorithm>
#include <thread>

namespace lvio {

Clock::time_point Pacing::pace(Timestamp stamp, const std::vector<PluginSlot*>& slots) {
  if (!started_) {
    started_ = true;
    wall_start_ = Clock::now();
    stamp0_ = stamp;
  }
  if (settings_.rate > 0) {
    const auto due = wall_start_ + std::chrono::nanoseconds(
                                       static_cast<std::int64_t>(static_cast<double>(stamp - stamp0_) / settings_.rate));
    std::this_thread::sleep_until(due);
    return due;
  }
  if (settings_.max_lag_s > 0) hold_within_lag(stamp, slots);
  return Clock::now();
}

bool Pacing::make_room(PluginSlot& slot, std::unique_lock<std::mutex>& lock) {
  if (settings_.rate == 0) {
    slot.space.wait(lock, [&] { return slot.queued_measurements < settings_.queue_capacity || slot.stop; });
    return false;
  }
  if (slot.queued_measurements < settings_.queue_capacity) return false;
  auto it = std::find_if(slot.queue.begin(), slot.queue.end(), [](const Task& t) { return t.measurement; });
  if (it == slot.queue.end()) return false;
  slot.queue.erase(it);
  --slot.queued_measurements;
  return true;
}

void Pacing::handled() {
  std::lock_guard lock(lag_m_);
  lag_cv_.notify_all();
}

bool Pacing::late(const Task& task) const {
  if (!task.measurement || settings_.rate <= 0) return false;
  return std::chrono::duration<double>(Clock::now() - task.due).count() > settings_.late_threshold_s;
}

void Pacing::hold_within_lag(Timestamp stamp, const std::vector<PluginSlot*>& slots) {
  const Timestamp horizon = stamp - from_seconds(settings_.max_lag_s);
  const auto caught_up = [&] {
    for (PluginSlot* slot : slots) {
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
  std::unique_lock lock(lag_m_);
  lag_cv_.wait(lock, caught_up);
}

}  // namespace lvio
