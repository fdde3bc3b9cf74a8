#pragma once
// Frame poses as plugins report them, kept relative to the keyframe current at the time, so that the written
// trajectory reflects every later correction of the keyframes. The frames come from one plugin (`from`, or the
// first to report); another plugin's frames fill in only while that one is silent (a lidar for a blind camera).
#include <mutex>
#include <string>
#include <vector>

#include "lvio/factor_graph.hpp"
#include "lvio/plugin.hpp"
#include "lvio/pose_history.hpp"

namespace lvio {

class TrajectoryRecorder {
 public:
  TrajectoryRecorder(const FactorGraph& graph, std::string from) : graph_(graph), from_(std::move(from)) {}
  void report(const std::string& plugin, Timestamp stamp, const Eigen::Isometry3d& T_world_body);
  std::size_t frame_count() const;
  static constexpr Timestamp kFillInGap = 300'000'000;  // ns: the main plugin is silent after this long
  std::vector<StampedPose> trajectory() const;

 private:
  struct Frame {
    Timestamp stamp;
    KeyframeRelativePose pose;  // as reported if its keyframe is gone
    bool fill_in;               // from another plugin than from_
  };
  const FactorGraph& graph_;
  mutable std::mutex mutex_;
  std::string from_;
  std::vector<Frame> frames_;
  Timestamp main_last_ = 0;  // newest stamp from_ reported
};

}  // namespace lvio
