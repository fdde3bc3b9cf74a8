#include "trajectory_recorder.hpp"

#include <algorithm>
#include <cstdlib>

namespace lvio {

void TrajectoryRecorder::insert(Frame f) {
  auto at = std::upper_bound(frames_.begin(), frames_.end(), f.stamp,
                             [](Timestamp s, const Frame& x) { return s < x.stamp; });
  frames_.insert(at, std::move(f));
}

std::pair<std::vector<TrajectoryRecorder::Frame>::iterator, std::vector<TrajectoryRecorder::Frame>::iterator>
TrajectoryRecorder::around(Timestamp stamp) {
  auto by_stamp = [](const Frame& f, Timestamp s) { return f.stamp < s; };
  return {std::lower_bound(frames_.begin(), frames_.end(), stamp - kMaxHalfPeriod, by_stamp),
          std::lower_bound(frames_.begin(), frames_.end(), stamp + kMaxHalfPeriod + 1, by_stamp)};
}

void TrajectoryRecorder::report(const std::string& plugin, Timestamp stamp, const Eigen::Isometry3d& T_world_body) {
  const auto kf = graph_.latest_keyframe();
  std::lock_guard lock(mutex_);
  if (from_.empty()) from_ = plugin;
  const bool fill_in = plugin != from_;
  auto reported = [](const Frame& f) { return f.kind != Kind::Predicted; };
  if (fill_in) {
    const bool main_silent = main_last_ == 0 || stamp - main_last_ > kFillInGap;
    auto last = std::find_if(frames_.rbegin(), frames_.rend(), reported);
    if (!main_silent || (last != frames_.rend() && stamp <= last->stamp)) return;
  } else {
    main_last_ = stamp;
    while (!frames_.empty() && frames_.back().kind == Kind::FillIn && frames_.back().stamp >= stamp) frames_.pop_back();
  }
  // A measured pose overrides the predictions around it.
  const auto [from, to] = around(stamp);
  frames_.erase(std::remove_if(from, to,
                               [&](const Frame& f) {
                                 return f.kind == Kind::Predicted && std::abs(f.stamp - stamp) < f.half_period;
                               }),
                to);
  insert({stamp, KeyframeRelativePose(T_world_body, kf), fill_in ? Kind::FillIn : Kind::Main});
}

void TrajectoryRecorder::add_predicted(Timestamp stamp, const Eigen::Isometry3d& T_world_body, Timestamp half_period) {
  half_period = std::min(half_period, kMaxHalfPeriod);
  const auto kf = graph_.latest_keyframe();
  std::lock_guard lock(mutex_);
  const auto [from, to] = around(stamp);
  const bool near_reported = std::any_of(from, to, [&](const Frame& f) {
    return f.kind != Kind::Predicted && std::abs(f.stamp - stamp) < half_period;
  });
  if (!near_reported) insert({stamp, KeyframeRelativePose(T_world_body, kf), Kind::Predicted, half_period});
}

std::string TrajectoryRecorder::main() const {
  std::lock_guard lock(mutex_);
  return from_;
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
  // A run of predicted frames ends where a measured frame disagrees with where the prediction was heading (the IMU
  // drifted through the outage). The difference is spread over the run in proportion to time since the last
  // measured frame, so the written trajectory has no jump at either end.
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].kind != Kind::Predicted) continue;
    std::size_t end = i;
    while (end < frames.size() && frames[end].kind == Kind::Predicted) ++end;
    const std::size_t first = i;
    i = end;
    if (end == frames.size()) continue;  // still predicting when the run ended: nothing to meet
    const StampedPose& a = end - first >= 2 ? out[end - 2] : (first > 0 ? out[first - 1] : out[end - 1]);
    const StampedPose& b = out[end - 1];
    if (a.stamp >= b.stamp) continue;
    const Eigen::Isometry3d expected = constant_velocity(a, b, out[end].stamp);
    const Eigen::Vector3d dp = out[end].pose.translation() - expected.translation();
    const Eigen::Quaterniond dq(out[end].pose.linear() * expected.linear().transpose());
    const Timestamp start = first > 0 ? out[first - 1].stamp : out[first].stamp;
    const double span = static_cast<double>(out[end].stamp - start);
    for (std::size_t k = first; k < end; ++k) {
      const double alpha = static_cast<double>(out[k].stamp - start) / span;
      Eigen::Isometry3d& T = out[k].pose;
      T.translation() += alpha * dp;
      const Eigen::Quaterniond q = Eigen::Quaterniond::Identity().slerp(alpha, dq) * Eigen::Quaterniond(T.linear());
      T.linear() = q.toRotationMatrix();
    }
  }
  return out;
}

std::vector<PredictedSpan> TrajectoryRecorder::predicted_spans() const {
  std::lock_guard lock(mutex_);
  std::vector<PredictedSpan> spans;
  bool open = false;
  for (const Frame& f : frames_) {
    if (f.kind != Kind::Predicted) {
      open = false;
      continue;
    }
    if (!open) spans.push_back({f.stamp, f.stamp, 0});
    open = true;
    spans.back().last = f.stamp;
    ++spans.back().frames;
  }
  return spans;
}

}  // namespace lvio
