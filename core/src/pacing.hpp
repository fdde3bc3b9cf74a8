#pragma once
// Pacing and back-pressure of threaded runs. With --rate R a measurement is let go at its playback time, R times
// faster than recorded; a plugin's queue holds at most queue_capacity measurements, and when the plugin falls
// behind the oldest is dropped and counted. As fast as possible (--rate max) nothing is dropped: a full queue
// blocks the reader, and so does a plugin more than max_lag of data behind another, until every plugin has handled
// the measurements older than the new stamp minus max_lag. Without that bound a fast plugin (the lidar) ran
// seconds of data ahead of a slow one (the stereo tracker), and the events between them met out of order. The lag
// throttle waits on a condition signalled whenever a plugin finishes a measurement.
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <vector>

#include "lvio/host/scheduler.hpp"
#include "plugin_slot.hpp"

namespace lvio {

class Pacing {
 public:
  explicit Pacing(const SchedulerSettings& settings) : settings_(settings) {}

  // The measurement's playback time, once it may go.
  Clock::time_point pace(Timestamp stamp, const std::vector<PluginSlot*>& slots);
  // With the slot's lock held, before a measurement joins its queue: drops the oldest queued measurement (returned
  // true; the caller accounts for it) or waits for space.
  bool make_room(PluginSlot& slot, std::unique_lock<std::mutex>& lock);
  // A plugin finished a measurement.
  void handled();
  bool late(const Task& task) const;  // handled past late_threshold after its playback time

 private:
  void hold_within_lag(Timestamp stamp, const std::vector<PluginSlot*>& slots);

  const SchedulerSettings& settings_;
  bool started_ = false;
  Clock::time_point wall_start_{};
  Timestamp stamp0_ = 0;
  std::mutex lag_m_;
  std::condition_variable lag_cv_;
};

}  // namespace lvio
