#include "trajectory_recorder.hpp"

namespace lvio {

void TrajectoryRecorder::report(const std::string& plugin, Timestamp stamp, const Eigen::Isometry3d& T_world_body) {
  const auto kf = graph_.latest_keyframe();
  std::lock_guard lock(mutex_);
  if (from_.empty()) from_ = plugin;
  const bool fill_in = plugin != from_;
  if (fill_in) {
    const bool main_silent = frames_.empty() || stamp - main_last_ > kFillInGap;
    if (!main_silent || (!frames_.empty() && stamp <= frames_.back().stamp)) return;
  } else {
    main_last_ = stamp;
    while (!frames_.empty() && frames_.back().fill_in && frames_.back().stamp >= stamp) frames_.pop_back();
  }
  frames_.push_back({stamp, KeyframeRelativePose(T_world_body, kf), fill_in});
}

std::size_t TrajectoryRecorder::frame_count() const {
  std::lock_guard lock(mutex_);
  return frames_.size();
}

std::vector<StampedPose> TrajectoryRecorder::trajectory() const {
  std::vector<Frame> frames;
  {
    std::lock_guard lock(mutex_);
    frames = frames_;
  }
  std::vector<StampedPose> out;
  out.reserve(frames.size());
  for (Frame& f : frames) {
    f.pose.follow(graph_);
    out.push_back({f.stamp, f.pose.pose()});
  }
  return out;
}

}  // namespace lvio
