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
  Frame f{stamp, 0, T_world_body, T_world_body, fill_in};
  if (kf) {
    f.keyframe = kf->id;
    f.relative = kf->pose().inverse() * T_world_body;
  }
  frames_.push_back(f);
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
  for (const Frame& f : frames) {
    const auto kf = f.keyframe ? graph_.keyframe(f.keyframe) : std::nullopt;
    out.push_back({f.stamp, kf ? Eigen::Isometry3d(kf->pose() * f.relative) : f.absolute});
  }
  return out;
}

}  // namespace lvio
