#pragma once
// Frame poses as plugins report them, kept relative to the keyframe current at the time, so that the written
// trajectory reflects every later correction of the keyframes. The frames come from one plugin (`from`, or the
// first to report); another plugin's frames fill in only while that one is silent (a lidar for a blind camera),
// and where no plugin reported, a pose predictor's (the IMU's) poses do, flagged as predicted.
#include <mutex>
#include <string>
#include <vector>

#include "lvio/factor_graph.hpp"
#include "lvio/host/scheduler.hpp"
#include "lvio/plugin.hpp"
#include "lvio/pose_history.hpp"

namespace lvio {

class TrajectoryRecorder {
 public:
  TrajectoryRecorder(const FactorGraph& graph, std::string from) : graph_(graph), from_(std::move(from)) {}
  void report(const std::string& plugin, Timestamp stamp, const Eigen::Isometry3d& T_world_body);
  // A predicted pose for a frame no plugin had: kept unless a reported frame lies within `half_period` of it
  // (at most kMaxHalfPeriod).
  void add_predicted(Timestamp stamp, const Eigen::Isometry3d& T_world_body, Timestamp half_period);
  // The plugin whose frames form the trajectory; empty until one reports.
  std::string main() const;
  std::size_t frame_count() const;
  static constexpr Timestamp kFillInGap = 300'000'000;  // ns: the main plugin is silent after this long
  std::vector<StampedPose> trajectory() const;
  // Runs of consecutive predicted frames.
  std::vector<PredictedSpan> predicted_spans() const;

 private:
  enum class Kind { Main, FillIn, Predicted };
  struct Frame {
    Timestamp stamp;
    KeyframeRelativePose pose;  // as reported if its keyframe is gone
    Kind kind;
    Timestamp half_period = 0;  // predicted frames: how near a reported one overrides it
  };
  void insert(Frame f);  // in stamp order; threaded plugins report after the stream has moved on
  // The frames that can be within a predicted frame's half period of `stamp`.
  std::pair<std::vector<Frame>::iterator, std::vector<Frame>::iterator> around(Timestamp stamp);
  static constexpr Timestamp kMaxHalfPeriod = 1'000'000'000;  // ns: a frame period is at most 2 s
  const FactorGraph& graph_;
  mutable std::mutex mutex_;
  std::string from_;
  std::vector<Frame> frames_;
  Timestamp main_last_ = 0;  // newest stamp from_ reported
};

}  // namespace lvio
