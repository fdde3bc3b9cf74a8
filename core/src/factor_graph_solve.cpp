// The local solve: choose the window and its factors, copy what they touch, solve unlocked, write back.
#include <ceres/covariance.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <chrono>
#include <functional>
#include <numeric>
#include <stdexcept>

#include "batched_cost.hpp"
#include "factor_graph_impl.hpp"

namespace lvio {

SolveReport FactorGraph::solve_local() {
  std::lock_guard solve_lock(impl_->solve_mutex);
  const auto start = std::chrono::steady_clock::now();

  // 1. Copy, under the lock, everything this solve reads; the solve itself runs unlocked on the copies so
  //    plugins keep adding factors meanwhile.
  SolveReport report;
  WindowCopy w;
  {
    std::lock_guard lock(impl_->mutex);
    w = impl_->copy_window(settings_, report);
  }
  const std::vector<WindowCopy::Residual>& residuals = w.residuals;
  SolveBlocks& blocks = w.blocks;
  const std::set<KeyframeId>& free = w.free;
  report.free_keyframes.assign(free.begin(), free.end());
  if (residuals.empty()) {
    report.message += "nothing to solve";
    return report;
  }

  // 2. Build and solve. Weights and robust kernels are attached here, from the families' current options.
  ceres::Problem problem(borrowing_problem_options());
  // One buffer, in block order: ceres::Covariance orders blocks by address, which must not depend on the heap's
  // history, or deterministic runs would differ in the last bits.
  std::size_t total = 0;
  for (const auto& [r, b] : blocks) total += b.values.size();
  std::vector<double> arena;
  arena.reserve(total);
  std::vector<double*> data_of;  // parallel to w.touched, which is in block order
  data_of.reserve(blocks.size());
  for (auto& [r, b] : blocks) {
    b.data = arena.data() + arena.size();
    data_of.push_back(b.data);
    arena.insert(arena.end(), b.values.begin(), b.values.end());
    problem.AddParameterBlock(b.data, static_cast<int>(b.values.size()), b.manifold);
    if (b.constant) problem.SetParameterBlockConstant(b.data);
  }
  const auto losses = family_losses(w.families);
  std::vector<const ceres::LossFunction*> loss_of;  // by family number
  for (const std::string& name : w.family_names) loss_of.push_back(losses.at(name).get());
  std::vector<double*> params;  // parallel to w.refs
  params.reserve(w.refs.size());
  for (const VariableRef& r : w.refs)
    params.push_back(data_of[std::lower_bound(w.touched.begin(), w.touched.end(), r) - w.touched.begin()]);
  auto blocks_of = [&](std::size_t i) { return params.data() + residuals[i].refs_at; };
  // Factors of one family on the same blocks (a keyframe pair's lidar points, a landmark's two cameras in one
  // keyframe) enter as one residual block, in the order of their first member (batched_cost.hpp).
  // Grouped by sorting indices on (family number, block addresses, index), which compares integers and pointers
  // only; blocks and addresses correspond one to one.
  auto key_less = [&](std::size_t a, std::size_t b) {
    if (residuals[a].family != residuals[b].family) return residuals[a].family < residuals[b].family;
    const std::size_t na = residuals[a].refs_size, nb = residuals[b].refs_size;
    if (na != nb) return na < nb;
    const double* const* pa = blocks_of(a);
    const double* const* pb = blocks_of(b);
    for (std::size_t k = 0; k < na; ++k)
      if (pa[k] != pb[k]) return std::less<const double*>()(pa[k], pb[k]);
    return a < b;
  };
  std::vector<std::size_t> order(residuals.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), key_less);
  // A group is a run of `order`; its members are in index order, as key_less ends on the index.
  struct Group {
    std::size_t begin, end;
  };
  std::vector<Group> groups;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    const std::size_t j = k > 0 ? order[k - 1] : i;
    const bool same = k > 0 && residuals[i].family == residuals[j].family &&
                      std::equal(blocks_of(i), blocks_of(i) + residuals[i].refs_size, blocks_of(j),
                                 blocks_of(j) + residuals[j].refs_size);
    if (same) groups.back().end = k + 1;
    else groups.push_back({k, k + 1});
  }
  // In the order of their first members, as the residuals came.
  std::sort(groups.begin(), groups.end(),
            [&](const Group& a, const Group& b) { return order[a.begin] < order[b.begin]; });
  std::vector<std::unique_ptr<BatchedCost>> batches;
  std::vector<ceres::ResidualBlockId> group_block;
  std::vector<std::size_t> group_index(residuals.size());
  for (const Group& g : groups) {
    const auto members_begin = order.begin() + g.begin, members_end = order.begin() + g.end;
    const WindowCopy::Residual& first = residuals[order[g.begin]];
    const ceres::LossFunction* loss = loss_of[first.family];
    double* const* group_blocks = blocks_of(order[g.begin]);
    const int n_blocks = static_cast<int>(first.refs_size);
    ceres::ResidualBlockId id;
    if (g.end - g.begin == 1) {
      id = problem.AddResidualBlock(first.cost.get(), const_cast<ceres::LossFunction*>(loss), group_blocks, n_blocks);
    } else {
      std::vector<const ceres::CostFunction*> members;
      members.reserve(g.end - g.begin);
      for (auto i = members_begin; i != members_end; ++i) members.push_back(residuals[*i].cost.get());
      batches.push_back(std::make_unique<BatchedCost>(std::move(members), loss));
      id = problem.AddResidualBlock(batches.back().get(), nullptr, group_blocks, n_blocks);
    }
    for (auto i = members_begin; i != members_end; ++i) group_index[*i] = group_block.size();
    group_block.push_back(id);
  }

  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(settings_.max_iterations, settings_.function_tolerance, settings_.num_threads), &problem,
               &summary);

  report.ran = true;
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.iterations = static_cast<int>(summary.iterations.size());
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.message += summary.message;

  for (auto& [r, b] : blocks) std::copy(b.data, b.data + b.values.size(), b.values.begin());

  // 3. Per-factor costs and per-family residual statistics at the solution.
  auto snapshot = std::make_shared<GraphSnapshot>();
  {
    std::vector<std::pair<const std::string*, double>> costs;
    costs.reserve(residuals.size());
    std::vector<double> r;
    for (std::size_t i = 0; i < residuals.size(); ++i) {
      const ceres::CostFunction& f = *residuals[i].cost;
      r.assign(static_cast<std::size_t>(f.num_residuals()), 0.0);
      double cost = 0;
      if (f.Evaluate(blocks_of(i), r.data(), nullptr))
        for (double x : r) cost += 0.5 * x * x;
      costs.emplace_back(&w.family_names[residuals[i].family], cost);
    }
    report.families = family_stats(costs, losses);
    snapshot->costs.reserve(costs.size());
    for (std::size_t i = 0; i < costs.size(); ++i) snapshot->costs.emplace_back(residuals[i].id, costs[i].second);
    std::sort(snapshot->costs.begin(), snapshot->costs.end());
  }
  std::optional<Eigen::Matrix<double, 6, 6>> leaving_information;
  if (w.leaving_predecessor && summary.IsSolutionUsable()) {
    // The constraint is relative: factors placing a single keyframe's position (GPS, position fixes) are left
    // out of its information, or the pose graph, which has its own absolute factors, would count them twice.
    const KeyframeId leaving = *free.begin();
    std::vector<ceres::ResidualBlockId> relative;
    std::vector<bool> taken(group_block.size(), false);  // a batch holds several of them
    for (std::size_t i = 0; i < residuals.size(); ++i) {
      bool touches = false, other = false, position = false;
      for (std::size_t k = 0; k < residuals[i].refs_size; ++k) {
        const VariableRef& r = w.refs[residuals[i].refs_at + k];
        if (r.kind != VariableRef::Kind::Keyframe) continue;
        (r.id == leaving ? touches : other) = true;
        position = position || r.block == StateBlock::Position;
      }
      if (!touches || (!other && position)) continue;
      if (!taken[group_index[i]]) relative.push_back(group_block[group_index[i]]);
      taken[group_index[i]] = true;
    }
    leaving_information = relative_information(problem, relative, blocks, leaving, *w.leaving_predecessor);
  }
  report.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  // 4. Write back what is still there and was free. An unusable solution leaves the graph as it was.
  std::lock_guard lock(impl_->mutex);
  if (summary.IsSolutionUsable()) {
    for (const auto& [r, b] : blocks) {
      if (b.constant || !impl_->exists(r)) continue;
      if (r.kind == VariableRef::Kind::Keyframe) {
        auto& kf = impl_->keyframes.at(r.id);
        std::copy(b.values.begin(), b.values.end(), kf.values.begin() + state_block_offset(r.block));
      } else {
        impl_->variables.at(r.id).values = b.values;
      }
    }
  } else {
    report.message = "solution unusable: " + report.message;
  }
  if (leaving_information) impl_->window_information[*free.begin()] = *leaving_information;
  for (const auto& [r, b] : blocks) {
    if (!impl_->exists(r)) continue;
    if (r.kind == VariableRef::Kind::Variable) {
      snapshot->variables.emplace(r.id, impl_->variables.at(r.id).values);
    } else if (!snapshot->keyframes.count(r.id)) {
      const auto& kf = impl_->keyframes.at(r.id);
      KeyframeState state = kf.meta;
      unpack_state(kf.values, state);
      snapshot->keyframes.emplace(r.id, state);
    }
  }
  report.snapshot = std::move(snapshot);
  impl_->last = report;
  return report;
}

}  // namespace lvio
