#pragma once
// The global side of the estimate: feeds the keyframe pose graph from the local window, solves it when a plugin
// asks, and moves the window's keyframes with the solution. Every keyframe is a node from its creation; a keyframe
// that leaves the window ties to its predecessor with the window's relative pose and information (family
// "window"), and the keyframes still in the window are tied provisionally, from their current estimates, at each
// global solve, so a factor on a recent keyframe (a loop, a GPS fix) pulls on the chain. A solution moves the
// keyframes that left the window to their solved poses and the window rigidly with the newest of them, so the
// trackers go on from corrected keyframes without a jump. Thread-safe.
#include <map>
#include <mutex>

#include "lvio/factor_graph.hpp"
#include "lvio/pose_graph.hpp"

namespace lvio {

class GlobalOptimizer {
 public:
  static constexpr const char* kWindowFamily = "window";

  GlobalOptimizer(FactorGraph& graph, PoseGraph& poses);

  void keyframe_added(KeyframeId id, const KeyframeState& initial);
  // After a local solve: its departures become the pose graph's window constraints.
  void window_solved(const SolveReport& local);
  // Solves the pose graph and applies it; the report carries a snapshot of every keyframe and variable after it.
  SolveReport solve();

 private:
  void tie_window();

  FactorGraph& graph_;
  PoseGraph& poses_;
  std::mutex m_;  // window_solved runs on the local optimizer's thread, solve on the global one's
  std::once_flag anchored_;
  KeyframeId newest_departed_ = 0;
  std::map<KeyframeId, FactorId> provisional_;  // keyframe → its provisional tie to its predecessor
};

}  // namespace lvio
