#include "lvio/pose_history.hpp"

#include "lvio/so3.hpp"

namespace lvio {

KeyframeRelativePose::KeyframeRelativePose(const Eigen::Isometry3d& T_world_body, KeyframeId anchor,
                                           const Eigen::Isometry3d& T_world_anchor)
    : anchor_(anchor), T_world_anchor_(T_world_anchor), T_anchor_body_(T_world_anchor.inverse() * T_world_body) {}

KeyframeRelativePose::KeyframeRelativePose(const Eigen::Isometry3d& T_world_body,
                                           const std::optional<KeyframeState>& anchor)
    : KeyframeRelativePose(T_world_body, anchor ? anchor->id : 0,
                           anchor ? anchor->pose() : Eigen::Isometry3d::Identity()) {}

bool KeyframeRelativePose::follow(const FactorGraph& graph) {
  if (!anchor_) return false;
  const auto kf = graph.keyframe(anchor_);
  if (kf) T_world_anchor_ = kf->pose();
  return kf.has_value();
}

bool KeyframeRelativePose::follow(const GraphSnapshot& snapshot) {
  const KeyframeState* kf = anchor_ ? snapshot.keyframe(anchor_) : nullptr;
  if (kf) T_world_anchor_ = kf->pose();
  return kf != nullptr;
}

Eigen::Isometry3d constant_velocity(const StampedPose& a, const StampedPose& b, Timestamp t) {
  const double span = to_seconds(b.stamp - a.stamp);
  if (span <= 0) return b.pose;
  return b.pose * scaled_motion(a.pose.inverse() * b.pose, to_seconds(t - b.stamp) / span);
}

void PoseHistory::remember(Timestamp stamp, const KeyframeRelativePose& pose) {
  if (!poses_.empty() && poses_.back().stamp >= stamp) poses_.clear();
  poses_.push_back({stamp, pose});
  while (poses_.size() > 2) poses_.pop_front();
}

void PoseHistory::reanchor(KeyframeId anchor, const Eigen::Isometry3d& T_world_anchor) {
  for (Entry& e : poses_) e.pose = KeyframeRelativePose(e.pose.pose(), anchor, T_world_anchor);
}

StampedPose PoseHistory::last() const { return {poses_.back().stamp, poses_.back().pose.pose()}; }

StampedPose PoseHistory::previous() const { return {poses_.front().stamp, poses_.front().pose.pose()}; }

std::optional<Eigen::Isometry3d> PoseHistory::predict(Timestamp t) const {
  if (poses_.empty()) return std::nullopt;
  if (poses_.size() < 2) return last().pose;
  return constant_velocity(previous(), last(), t);
}

Eigen::Vector3d PoseHistory::velocity() const {
  if (poses_.size() < 2) return Eigen::Vector3d::Zero();
  const StampedPose a = previous(), b = last();
  const double dt = to_seconds(b.stamp - a.stamp);
  return dt > 0 ? Eigen::Vector3d((b.pose.translation() - a.pose.translation()) / dt) : Eigen::Vector3d::Zero();
}

}  // namespace lvio
