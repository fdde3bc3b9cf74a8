#pragma once
// The pose prediction the IMU offers other plugins (PluginContext::provide_pose_prediction): the latest keyframe's
// optimized state, read from the graph at call time, propagated with the samples since. Calls come from other
// plugins' threads, so everything here is behind its own mutex; the graph is only called with that mutex released.
#include <deque>
#include <mutex>
#include <optional>

#include "imu_samples.hpp"
#include "lvio/factor_graph.hpp"

namespace lvio::imu {

class PosePredictor {
 public:
  PosePredictor(const FactorGraph& graph, VariableId gravity, double gravity_magnitude, Timestamp max_extrapolation);

  // Propagate from this keyframe from now on, for stamps from its own; the few keyframes before it stay bases for
  // earlier stamps (a lidar deskewing the sweep that ends at the new keyframe asks for the 0.1 s before it).
  void rebase(KeyframeId id, Timestamp stamp);
  void add_sample(const StampedSample& s);
  // T_world_body at t, from the newest base at or before t; nullopt before the oldest base, or further than
  // max_extrapolation past the last sample.
  std::optional<Eigen::Isometry3d> predict(Timestamp t) const;

 private:
  const FactorGraph& graph_;
  const VariableId gravity_;
  const double g_;
  const Timestamp max_extrapolation_;
  mutable std::mutex mutex_;
  struct Base {
    KeyframeId id;
    Timestamp stamp;
  };
  static constexpr std::size_t kBases = 3;
  std::deque<Base> bases_;             // oldest first
  std::deque<StampedSample> samples_;  // from the last one at or before the oldest base's stamp
};

}  // namespace lvio::imu
