// The local solve: choose the window and its factors, copy what they touch, solve unlocked, write back.
#include <chrono>

#include "factor_graph_impl.hpp"

namespace lvio {

SolveReport FactorGraph::solve_local() {
  std::lock_guard solve_lock(impl_->solve_mutex);
  const auto start = std::chrono::steady_clock::now();

  // 1. Snapshot, under the lock, everything this solve reads; the solve itself runs unlocked on copies so
  //    plugins keep adding factors meanwhile.
  using Block = SolveBlock;
  struct Residual {
    FactorId id;
    std::string family;
    std::shared_ptr<ceres::CostFunction> cost;
    std::vector<VariableRef> refs;
  };
  std::map<VariableRef, Block> blocks;
  std::vector<Residual> residuals;
  std::map<std::string, FamilyOptions> families;
  std::set<KeyframeId> free;
  std::optional<Eigen::Quaterniond> leaving_predecessor;  // of the oldest free keyframe, when the window is full
  // Keeps manifolds alive for the unlocked solve even if a plugin removes their variable meanwhile.
  std::vector<std::shared_ptr<ceres::Manifold>> manifold_owners;
  SolveReport report;
  {
    std::lock_guard lock(impl_->mutex);
    families = impl_->families;
    // The newest window_size keyframes, plus any never solved yet: when solves are coalesced under load, a
    // keyframe must not slide out of the window without having been optimized once.
    auto it = impl_->keyframes.rbegin();
    for (int n = 0; it != impl_->keyframes.rend(); ++it, ++n) {
      if (n >= settings_.window_size && it->first <= impl_->last_local_solved) break;
      free.insert(it->first);
    }
    if (!impl_->keyframes.empty()) impl_->last_local_solved = impl_->keyframes.rbegin()->first;

    // The window slides before its factors are gathered: what leaves it is folded into the prior (marginalize)
    // or stays with the leaving keyframes fixed (fix), and what no solve can reach again is freed.
    if (!free.empty()) {
      if (settings_.old_keyframes == OldKeyframes::Marginalize)
        impl_->marginalize_before(*free.begin(), settings_.anchor_first_keyframe);
      report.departures = impl_->retire_before(*free.begin());
      auto oldest = impl_->keyframes.find(*free.begin());
      if (free.size() >= static_cast<std::size_t>(settings_.window_size) && oldest != impl_->keyframes.begin())
        leaving_predecessor = Eigen::Quaterniond(std::prev(oldest)->second.values.data());
      for (const std::string& why : std::exchange(impl_->marginalization_failures, {}))
        report.message += "marginalization skipped: " + why + "; ";
    }

    auto wanted_family = [&](const Impl::FactorEntry& f) {
      const FamilyOptions& o = families.at(f.family);
      return o.weight != 0.0 && o.in_local;
    };
    // Factors enter the problem in id order, whichever index found them.
    std::set<FactorId> chosen, extra;
    for (KeyframeId k : free) {
      auto owner = impl_->factors_of.find({VariableRef::Kind::Keyframe, k});
      if (owner == impl_->factors_of.end()) continue;
      for (FactorId id : owner->second)
        if (wanted_family(impl_->factors.at(id))) chosen.insert(id);
    }
    std::set<VariableRef> touched;
    for (FactorId id : chosen) {
      const auto& f = impl_->factors.at(id);
      touched.insert(f.refs.begin(), f.refs.end());
    }
    {
      for (const VariableRef& r : touched) {
        if (r.kind != VariableRef::Kind::Variable) continue;
        auto vo = impl_->variable_only_of.find(r.id);
        if (vo == impl_->variable_only_of.end()) continue;
        for (FactorId id : vo->second) {
          const auto& f = impl_->factors.at(id);
          if (wanted_family(f) && std::all_of(f.refs.begin(), f.refs.end(),
                                              [&](const VariableRef& v) { return touched.count(v) > 0; }))
            extra.insert(id);
        }
      }
      for (FactorId id : impl_->floating)
        if (wanted_family(impl_->factors.at(id))) extra.insert(id);
    }
    for (const std::set<FactorId>* ids : {&chosen, &extra})
      for (FactorId id : *ids) {
        const auto& f = impl_->factors.at(id);
        residuals.push_back({id, f.family, f.cost, f.refs});
        touched.insert(f.refs.begin(), f.refs.end());
      }
    for (const VariableRef& r : touched) {
      Block b;
      if (r.kind == VariableRef::Kind::Keyframe) {
        const auto& kf = impl_->keyframes.at(r.id);
        const int off = state_block_offset(r.block);
        b.values.assign(kf.values.begin() + off, kf.values.begin() + off + state_block_size(r.block));
        b.manifold = r.block == StateBlock::Rotation ? impl_->quaternion.get() : nullptr;
        const bool anchored = settings_.anchor_first_keyframe && r.id == impl_->first_keyframe &&
                              (r.block == StateBlock::Rotation || r.block == StateBlock::Position);
        b.constant = !free.count(r.id) || kf.constant.count(r.block) || anchored;
      } else {
        const auto& v = impl_->variables.at(r.id);
        b.values = v.values;
        b.manifold = v.manifold.get();
        b.constant = v.constant;
        if (v.manifold) manifold_owners.push_back(v.manifold);
      }
      blocks.emplace(r, std::move(b));
    }
  }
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
  for (auto& [r, b] : blocks) {
    b.data = arena.data() + arena.size();
    arena.insert(arena.end(), b.values.begin(), b.values.end());
    problem.AddParameterBlock(b.data, static_cast<int>(b.values.size()), b.manifold);
    if (b.constant) problem.SetParameterBlockConstant(b.data);
  }
  const auto losses = family_losses(families);
  std::vector<ceres::ResidualBlockId> ids;
  for (const Residual& res : residuals) {
    std::vector<double*> params;
    for (const VariableRef& r : res.refs) params.push_back(blocks.at(r).data);
    ids.push_back(problem.AddResidualBlock(res.cost.get(), losses.at(res.family).get(), params));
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
  double total_weighted = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    double cost = 0, weighted = 0;
    problem.EvaluateResidualBlock(ids[i], false, &cost, nullptr, nullptr);
    problem.EvaluateResidualBlock(ids[i], true, &weighted, nullptr, nullptr);
    snapshot->costs.emplace(residuals[i].id, cost);
    FamilyStats& s = report.families[residuals[i].family];
    s.count += 1;
    s.mean_cost += cost;
    s.max_cost = std::max(s.max_cost, cost);
    s.weighted_cost += weighted;
    total_weighted += weighted;
  }
  for (auto& [family, s] : report.families) {
    s.mean_cost /= std::max(1, s.count);
    s.chi2_share = total_weighted > 0 ? s.weighted_cost / total_weighted : 0.0;
  }
  std::optional<Eigen::Matrix<double, 6, 6>> leaving_information;
  if (leaving_predecessor && summary.IsSolutionUsable()) {
    // The constraint is relative: factors placing a single keyframe's position (GPS, position fixes) are left
    // out of its information, or the pose graph, which has its own absolute factors, would count them twice.
    const KeyframeId leaving = *free.begin();
    std::vector<ceres::ResidualBlockId> relative;
    for (std::size_t i = 0; i < residuals.size(); ++i) {
      std::set<KeyframeId> keyframes;
      bool position = false;
      for (const VariableRef& r : residuals[i].refs)
        if (r.kind == VariableRef::Kind::Keyframe) {
          keyframes.insert(r.id);
          position = position || r.block == StateBlock::Position;
        }
      if (!keyframes.count(leaving) || (keyframes.size() == 1 && position)) continue;
      relative.push_back(ids[i]);
    }
    leaving_information = relative_information(problem, relative, blocks, leaving, *leaving_predecessor);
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
