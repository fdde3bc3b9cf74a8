#include "global_optimizer.hpp"

#include <chrono>
#include <stdexcept>

#include "factor_graph_impl.hpp"

namespace lvio {

GlobalOptimizer::GlobalOptimizer(FactorGraph& graph, PoseGraph& poses) : graph_(graph), poses_(poses) {
  poses_.register_family(kWindowFamily, {});
}

void GlobalOptimizer::keyframe_added(KeyframeId id, const KeyframeState& initial) {
  poses_.add_node(id, initial.stamp, initial.pose());
  // The gauge: where the window anchors its first pose, so does the pose graph; otherwise (GPS) its factors do.
  std::call_once(anchored_, [&] {
    if (graph_.settings().anchor_first_keyframe) {
      poses_.set_fixed(id, true);
      anchor_ = id;
    }
  });
}

void GlobalOptimizer::request(WindowMotion window) {
  std::lock_guard lock(m_);
  follow_ = follow_ || window == WindowMotion::Follow;
}

void GlobalOptimizer::window_solved(const SolveReport& local) {
  std::lock_guard lock(m_);
  for (const WindowDeparture& d : local.departures) {
    if (!poses_.has_node(d.from) || !poses_.has_node(d.to)) continue;
    if (auto p = provisional_.find(d.to); p != provisional_.end()) {
      poses_.remove_factor(p->second);
      provisional_.erase(p);
    }
    try {
      poses_.add_relative(kWindowFamily, d.from, d.to, d.T_from_to, d.information);
    } catch (const std::invalid_argument&) {
      // An information matrix round-off made indefinite must not cost the chain its link.
      poses_.add_relative(kWindowFamily, d.from, d.to, d.T_from_to, default_departure_information());
    }
    if (d.to != anchor_) poses_.set_fixed(d.to, false);
    if (const auto kf = graph_.keyframe(d.to)) poses_.set_pose(d.to, kf->pose());
    if (const auto kf = graph_.keyframe(d.from)) poses_.set_pose(d.from, kf->pose());
    newest_departed_ = std::max(newest_departed_, d.to);
  }
}

std::optional<std::pair<KeyframeId, Eigen::Isometry3d>> GlobalOptimizer::tie_window(bool free) {
  for (const auto& [kf, factor] : provisional_) poses_.remove_factor(factor);
  provisional_.clear();
  const std::vector<KeyframeState> all = graph_.keyframes();
  const KeyframeState* prev = nullptr;
  std::optional<std::pair<KeyframeId, Eigen::Isometry3d>> newest;
  for (const KeyframeState& s : all) {
    if (s.id < newest_departed_) continue;
    if (!poses_.has_node(s.id)) continue;
    poses_.set_pose(s.id, s.pose());
    if (s.id > newest_departed_) {
      poses_.set_fixed(s.id, !free || s.id == anchor_);
      newest.emplace(s.id, s.pose());
    }
    if (prev && s.id > newest_departed_)
      provisional_[s.id] = poses_.add_relative(kWindowFamily, prev->id, s.id, prev->pose().inverse() * s.pose(),
                                               default_departure_information());
    prev = &s;
  }
  return newest;
}

SolveReport GlobalOptimizer::solve() {
  KeyframeId departed = 0;
  bool follow = false;
  std::optional<std::pair<KeyframeId, Eigen::Isometry3d>> newest;  // the window's newest keyframe, as tied
  {
    std::lock_guard lock(m_);
    follow = std::exchange(follow_, false);
    newest = tie_window(follow);
    departed = newest_departed_;
  }
  // Unlocked: the local window goes on sliding meanwhile; what departs now moves with the window below.
  const PoseGraph::Result r = poses_.solve();
  SolveReport report;
  report.ran = r.ran;
  report.converged = r.converged;
  report.iterations = r.iterations;
  report.initial_cost = r.initial_cost;
  report.final_cost = r.final_cost;
  report.solve_ms = r.solve_ms;
  report.families = r.families;
  report.message = r.message;
  const auto keep_follow = [&] {  // a Follow that could not move the window waits for the next solve
    std::lock_guard lock(m_);
    follow_ = follow_ || follow;
  };
  if (!r.ran) {
    keep_follow();
    return report;
  }
  // The keyframes behind the window take the solution.
  std::map<KeyframeId, Eigen::Isometry3d> moved;
  for (const auto& [id, T] : r.corrected)
    if (id <= departed) moved.emplace(id, T);
  std::optional<Eigen::Isometry3d> window;  // Follow: how the window moves, as its newest keyframe did in the solve
  if (follow) {
    // Nothing behind the window to move against (the loop's far end still in it), or the window's newest keyframe
    // not solved: this solution, found with the window free, is not applied at all.
    if (moved.empty() || !newest || !r.corrected.count(newest->first)) {
      keep_follow();
      return report;
    }
    window = r.corrected.at(newest->first) * newest->second.inverse();
  } else if (const auto latest = graph_.latest_keyframe(); latest && !moved.empty() && latest->id > moved.rbegin()->first) {
    moved.emplace(latest->id, latest->pose());  // Hold: the newest keyframe, at its own pose, keeps the window put
  }
  if (moved.empty() && !window) return report;
  // The window went on sliding meanwhile; it moves as it is now, under the graph's lock.
  graph_.correct_keyframes(moved, window);
  report.snapshot = graph_.snapshot();
  for (const auto& [id, T] : moved) report.free_keyframes.push_back(id);
  if (window)
    for (const auto& [id, s] : report.snapshot->keyframes)
      if (id > departed && !moved.count(id)) report.free_keyframes.push_back(id);
  return report;
}

}  // namespace lvio
