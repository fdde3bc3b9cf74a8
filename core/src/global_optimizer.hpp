#pragma once
// The global side of the estimate: feeds the keyframe pose graph from the local window, solves it when a plugin
// asks, and moves the window's keyframes with the solution. Every keyframe is a node from its creation; a keyframe
// that leaves the window ties to its predecessor with the window's relative pose and information (family
// "window"), and the keyframes still in the window are tied provisionally, from their current estimates, at each
// global solve, and held fixed there: the window owns its estimate (and its own GPS or position factors), so the
// pose graph bends the past onto it rather than moving it. The keyframes that left the window take the solution.
// A request with WindowMotion::Follow (loop closure) frees the window in the solve instead, and then moves it
// rigidly with its newest keyframe's solution, so the window's own factors keep their residuals.
// Thread-safe.
#include <map>
#include <mutex>
#include <optional>
#include <utility>

#include "lvio/factor_graph.hpp"
#include "lvio/plugin.hpp"
#include "lvio/pose_graph.hpp"

namespace lvio {

class GlobalOptimizer {
 public:
  static constexpr const char* kWindowFamily = "window";

  GlobalOptimizer(FactorGraph& graph, PoseGraph& poses);

  void keyframe_added(KeyframeId id, const KeyframeState& initial);
  // For the next solve; Follow stays until a solve has moved the window with it.
  void request(WindowMotion window);
  // After a local solve: its departures become the pose graph's window constraints.
  void window_solved(const SolveReport& local);
  // Solves the pose graph and applies it; the report carries a snapshot of every keyframe and variable after it.
  SolveReport solve();

 private:
  // Ties the window's keyframes to each other from their current estimates, held fixed unless `free`; returns
  // the newest keyframe tied and its pose then.
  std::optional<std::pair<KeyframeId, Eigen::Isometry3d>> tie_window(bool free);

  FactorGraph& graph_;
  PoseGraph& poses_;
  std::mutex m_;  // window_solved runs on the local optimizer's thread, solve on the global one's
  std::once_flag anchored_;
  KeyframeId anchor_ = 0;  // the first keyframe when the window anchors it: fixed here too
  KeyframeId newest_departed_ = 0;
  bool follow_ = false;  // the next solve moves the window
  std::map<KeyframeId, FactorId> provisional_;  // keyframe → its provisional tie to its predecessor
};

}  // namespace lvio
