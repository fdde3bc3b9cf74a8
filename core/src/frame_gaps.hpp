#pragma once
// Which frames the trajectory's plugin never got: the stamps, on the grid of its input's period, of a stretch in
// which its channels carried nothing (a camera outage). A pose predictor stands in for them
// (TrajectoryRecorder::add_predicted). Fed from the merged stream, in stamp order, so the answer does not depend on
// how far the plugin's own thread lags behind.
#include <deque>
#include <vector>

#include "lvio/measurement.hpp"

namespace lvio {

class FrameGaps {
 public:
  // Stamps further than `max_span` after the last input are left empty: an IMU alone drifts quadratically.
  explicit FrameGaps(Timestamp max_span) : max_span_(max_span) {}
  // A measurement on one of the plugin's channels.
  void input(Timestamp stamp);
  // The stream has reached `now`: the missed stamps not returned before. A stamp is missed once the stream is half a
  // period past it with no input since the last one.
  std::vector<Timestamp> missed(Timestamp now);
  // The input's period: the shortest of its recent intervals (a dropped frame doubles one, never halves it); 0
  // before two inputs.
  Timestamp period() const;

 private:
  static constexpr std::size_t kIntervals = 8;
  Timestamp max_span_;
  Timestamp last_ = 0, filled_ = 0;  // the last input; the last stamp returned after it
  bool any_ = false;
  std::deque<Timestamp> intervals_;
};

}  // namespace lvio
