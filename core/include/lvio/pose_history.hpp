#pragma once
// Poses a plugin keeps between frames, held relative to a keyframe so that they move when a solve or a global
// correction moves it, and the constant-velocity prediction from the last two of them. A frame tracked against the
// window's old estimate is only meaningful relative to that estimate: holding it relative to a keyframe keeps the
// motion between frames intact when the keyframe moves, where a world pose would jump by the correction.
//
// The anchor's pose is cached and moves only when the plugin says so: from the graph (follow(graph), what the graph
// holds now) or from an optimization event's snapshot (follow(snapshot)), whichever the plugin's other state is
// consistent with.
#include <Eigen/Geometry>
#include <deque>
#include <optional>

#include "lvio/factor_graph.hpp"
#include "lvio/source.hpp"

namespace lvio {

class KeyframeRelativePose {
 public:
  KeyframeRelativePose() = default;
  // T_world_body held relative to keyframe `anchor`, whose pose it was computed against is T_world_anchor.
  KeyframeRelativePose(const Eigen::Isometry3d& T_world_body, KeyframeId anchor, const Eigen::Isometry3d& T_world_anchor);
  // Relative to a keyframe as the graph holds it (FactorGraph::latest_keyframe()); without one, a world pose.
  KeyframeRelativePose(const Eigen::Isometry3d& T_world_body, const std::optional<KeyframeState>& anchor);

  Eigen::Isometry3d pose() const { return T_world_anchor_ * T_anchor_body_; }  // T_world_body
  KeyframeId anchor() const { return anchor_; }
  // The anchor moved to T_world_anchor; the pose moves with it.
  void follow(const Eigen::Isometry3d& T_world_anchor) { T_world_anchor_ = T_world_anchor; }
  // From the graph or a snapshot; false (and the pose as it was) when the anchor is not in it.
  bool follow(const FactorGraph& graph);
  bool follow(const GraphSnapshot& snapshot);

 private:
  KeyframeId anchor_ = 0;  // 0: none
  Eigen::Isometry3d T_world_anchor_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_anchor_body_ = Eigen::Isometry3d::Identity();
};

// The body motion from a to b, continued to t at constant velocity (body frame, rotation about the same axis).
Eigen::Isometry3d constant_velocity(const StampedPose& a, const StampedPose& b, Timestamp t);

// The last two poses a plugin estimated, each relative to a keyframe (the newest at the time): constant-velocity
// prediction and the velocity of a new keyframe, for plugins without (or before) an IMU's prediction.
class PoseHistory {
 public:
  // A stamp not after the last one starts the history over (time went back).
  void remember(Timestamp stamp, const KeyframeRelativePose& pose);
  // Holds every pose relative to `anchor` from now on (a tracker's new keyframe): they then move rigidly with it,
  // which keeps the motion between them, the one tracking measured.
  void reanchor(KeyframeId anchor, const Eigen::Isometry3d& T_world_anchor);
  void clear() { poses_.clear(); }
  bool empty() const { return poses_.empty(); }
  std::size_t size() const { return poses_.size(); }
  StampedPose last() const;      // requires !empty()
  StampedPose previous() const;  // requires size() == 2
  // At t: constant velocity from the last two, the last pose alone if there is one, nullopt if none.
  std::optional<Eigen::Isometry3d> predict(Timestamp t) const;
  // m/s in the world frame between the last two; zero with fewer.
  Eigen::Vector3d velocity() const;
  template <class Source>
  void follow(const Source& graph_or_snapshot) {
    for (Entry& e : poses_) e.pose.follow(graph_or_snapshot);
  }

 private:
  struct Entry {
    Timestamp stamp;
    KeyframeRelativePose pose;
  };
  std::deque<Entry> poses_;
};

}  // namespace lvio
