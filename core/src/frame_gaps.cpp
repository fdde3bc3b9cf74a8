#include "frame_gaps.hpp"

#include <algorithm>

namespace lvio {

void FrameGaps::input(Timestamp stamp) {
  if (any_ && stamp > last_) {
    intervals_.push_back(stamp - last_);
    if (intervals_.size() > kIntervals) intervals_.pop_front();
  }
  if (!any_ || stamp > last_) last_ = stamp;
  any_ = true;
  filled_ = last_;
}

Timestamp FrameGaps::period() const {
  return intervals_.empty() ? 0 : *std::min_element(intervals_.begin(), intervals_.end());
}

std::vector<Timestamp> FrameGaps::missed(Timestamp now) {
  std::vector<Timestamp> out;
  const Timestamp p = period();
  if (!any_ || p <= 0) return out;
  for (Timestamp s = filled_ + p; s + p / 2 <= now && s - last_ <= max_span_; s += p) {
    out.push_back(s);
    filled_ = s;
  }
  return out;
}

}  // namespace lvio
