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

void GlobalOptimizer::tie_window() {
  for (const auto& [kf, factor] : provisional_) poses_.remove_factor(factor);
  provisional_.clear();
  const std::vector<KeyframeState> all = graph_.keyframes();
  const KeyframeState* prev = nullptr;
  for (const KeyframeState& s : all) {
    if (s.id < newest_departed_) continue;
    if (!poses_.has_node(s.id)) continue;
    poses_.set_pose(s.id, s.pose());
    if (s.id > newest_departed_) poses_.set_fixed(s.id, true);  // the window owns these
    if (prev && s.id > newest_departed_)
      provisional_[s.id] = poses_.add_relative(kWindowFamily, prev->id, s.id, prev->pose().inverse() * s.pose(),
                                               default_departure_information());
    prev = &s;
  }
}

SolveReport GlobalOptimizer::solve() {
  KeyframeId departed = 0;
  {
    std::lock_guard lock(m_);
    tie_window();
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
  if (!r.ran) return report;
  // The keyframes behind the window take the solution; the window follows the newest of them rigidly.
  std::map<KeyframeId, Eigen::Isometry3d> moved;
  for (const auto& [id, T] : r.corrected)
    if (id <= departed) moved.emplace(id, T);
  if (moved.empty()) return report;
  // The window held still in this solve; its newest keyframe, at its own pose, keeps every window keyframe put.
  if (const auto newest = graph_.latest_keyframe(); newest && newest->id > moved.rbegin()->first)
    moved.emplace(newest->id, newest->pose());
  graph_.correct_keyframes(moved);
  report.snapshot = graph_.snapshot();
  for (const auto& [id, T] : moved) report.free_keyframes.push_back(id);
  return report;
}

}  // namespace lvio
