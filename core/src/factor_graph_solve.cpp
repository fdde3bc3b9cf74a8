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
  std::vector<VariableRef> touched;  // the keys of `blocks`, sorted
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

    // Sorted vectors, not sets: a three-sensor window gathers ~15 000 factors, and node-based sets and per-factor
    // map lookups took longer than building the Ceres problem.
    std::map<std::string, bool> wanted;
    for (const auto& [name, o] : families) wanted.emplace(name, o.weight != 0.0 && o.in_local);
    using Chosen = std::pair<FactorId, const Impl::FactorEntry*>;
    auto by_id = [](const Chosen& x, const Chosen& y) { return x.first < y.first; };
    auto same_id = [](const Chosen& x, const Chosen& y) { return x.first == y.first; };
    auto sort_unique = [](auto& v, auto less, auto equal) {
      std::sort(v.begin(), v.end(), less);
      v.erase(std::unique(v.begin(), v.end(), equal), v.end());
    };
    // Most factors in a row share a family: the name is looked up when it changes.
    const std::string* last_family = nullptr;
    bool last_wanted = false;
    auto is_wanted = [&](const Impl::FactorEntry& f) {
      if (!last_family || f.family != *last_family) {
        last_family = &f.family;
        last_wanted = wanted.at(f.family);
      }
      return last_wanted;
    };
    std::vector<FactorId> window_ids;
    for (KeyframeId k : free) {
      auto owner = impl_->factors_of.find({VariableRef::Kind::Keyframe, k});
      if (owner != impl_->factors_of.end())
        window_ids.insert(window_ids.end(), owner->second.begin(), owner->second.end());
    }
    std::sort(window_ids.begin(), window_ids.end());
    window_ids.erase(std::unique(window_ids.begin(), window_ids.end()), window_ids.end());
    // The window holds most live factors, so walking the id-ordered map beats a lookup per id.
    std::vector<Chosen> chosen, extra;
    chosen.reserve(window_ids.size());
    auto entry = impl_->factors.begin();
    for (FactorId id : window_ids) {
      while (entry != impl_->factors.end() && entry->first < id) ++entry;
      if (entry == impl_->factors.end() || entry->first != id) throw std::logic_error("factor index out of step");
      if (is_wanted(entry->second)) chosen.emplace_back(id, &entry->second);
    }
    // A window's factors name a few dozen keyframe blocks tens of thousands of times, and variables a few times
    // each: the keyframe blocks go to a small set, the variables to a vector sorted once.
    std::vector<VariableRef> keyframe_blocks;  // sorted; a few dozen, searched in place
    std::vector<VariableRef> variables;
    auto note = [&](const std::vector<VariableRef>& refs) {
      for (const VariableRef& r : refs) {
        if (r.kind == VariableRef::Kind::Keyframe) {
          auto at = std::lower_bound(keyframe_blocks.begin(), keyframe_blocks.end(), r);
          if (at == keyframe_blocks.end() || !(*at == r)) keyframe_blocks.insert(at, r);
        } else {
          variables.push_back(r);
        }
      }
    };
    // Keyframe blocks sort before variables (VariableRef orders by kind first).
    auto collect_touched = [&] {
      sort_unique(variables, std::less<VariableRef>(), std::equal_to<VariableRef>());
      touched.assign(keyframe_blocks.begin(), keyframe_blocks.end());
      touched.insert(touched.end(), variables.begin(), variables.end());
    };
    for (const auto& c : chosen) note(c.second->refs);
    collect_touched();
    auto is_touched = [&](const VariableRef& v) { return std::binary_search(touched.begin(), touched.end(), v); };
    for (const VariableRef& r : touched) {
      if (r.kind != VariableRef::Kind::Variable) continue;
      auto vo = impl_->variable_only_of.find(r.id);
      if (vo == impl_->variable_only_of.end()) continue;
      for (FactorId id : vo->second) {
        const auto& f = impl_->factors.at(id);
        if (is_wanted(f) && std::all_of(f.refs.begin(), f.refs.end(), is_touched)) extra.emplace_back(id, &f);
      }
    }
    for (FactorId id : impl_->floating) {
      const auto& f = impl_->factors.at(id);
      if (is_wanted(f)) extra.emplace_back(id, &f);
    }
    // Factors enter the problem in id order, whichever index found them.
    sort_unique(extra, by_id, same_id);
    residuals.reserve(chosen.size() + extra.size());
    for (const auto& [id, f] : chosen) residuals.push_back({id, f->family, f->cost, f->refs});
    for (const auto& [id, f] : extra) {
      residuals.push_back({id, f->family, f->cost, f->refs});
      note(f->refs);  // the chosen factors' blocks are noted already
    }
    collect_touched();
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
      blocks.emplace_hint(blocks.end(), r, std::move(b));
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
  std::vector<double*> data_of;  // parallel to `touched`, which is in block order
  data_of.reserve(blocks.size());
  for (auto& [r, b] : blocks) {
    b.data = arena.data() + arena.size();
    data_of.push_back(b.data);
    arena.insert(arena.end(), b.values.begin(), b.values.end());
    problem.AddParameterBlock(b.data, static_cast<int>(b.values.size()), b.manifold);
    if (b.constant) problem.SetParameterBlockConstant(b.data);
  }
  const auto losses = family_losses(families);
  std::vector<double*> params;         // every residual's parameter blocks, flat
  std::vector<std::size_t> params_at;  // residual i's start at params_at[i]
  params_at.reserve(residuals.size());
  for (const Residual& res : residuals) {
    params_at.push_back(params.size());
    for (const VariableRef& r : res.refs)
      params.push_back(data_of[std::lower_bound(touched.begin(), touched.end(), r) - touched.begin()]);
  }
  // Factors of one family on the same blocks (a keyframe pair's lidar points, a landmark's two cameras in one
  // keyframe) enter as one residual block, in the order of their first member (batched_cost.hpp).
  // Grouped by sorting indices on (family number, block addresses, index), which compares integers and pointers
  // only; blocks and addresses correspond one to one.
  std::map<std::string, int> family_number;
  for (const auto& [name, o] : families) family_number.emplace(name, static_cast<int>(family_number.size()));
  std::vector<int> family_of(residuals.size());
  for (std::size_t i = 0; i < residuals.size(); ++i) family_of[i] = family_number.at(residuals[i].family);
  auto key_less = [&](std::size_t a, std::size_t b) {
    if (family_of[a] != family_of[b]) return family_of[a] < family_of[b];
    const std::size_t na = residuals[a].refs.size(), nb = residuals[b].refs.size();
    if (na != nb) return na < nb;
    for (std::size_t k = 0; k < na; ++k)
      if (params[params_at[a] + k] != params[params_at[b] + k])
        return std::less<const double*>()(params[params_at[a] + k], params[params_at[b] + k]);
    return a < b;
  };
  std::vector<std::size_t> order(residuals.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), key_less);
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    const bool same =
        k > 0 && family_of[i] == family_of[order[k - 1]] &&
        std::equal(params.begin() + params_at[i], params.begin() + params_at[i] + residuals[i].refs.size(),
                   params.begin() + params_at[order[k - 1]],
                   params.begin() + params_at[order[k - 1]] + residuals[order[k - 1]].refs.size());
    if (!same) groups.emplace_back();
    groups.back().push_back(i);
  }
  // In the order of their first members, as the residuals came.
  std::sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) { return a.front() < b.front(); });
  std::vector<std::unique_ptr<BatchedCost>> batches;
  std::vector<ceres::ResidualBlockId> group_block;
  std::vector<std::size_t> group_index(residuals.size());
  for (const std::vector<std::size_t>& group : groups) {
    const Residual& first = residuals[group.front()];
    const ceres::LossFunction* loss = losses.at(first.family).get();
    std::vector<double*> blocks_of_group(params.begin() + params_at[group.front()],
                                         params.begin() + params_at[group.front()] + first.refs.size());
    ceres::ResidualBlockId id;
    if (group.size() == 1) {
      id = problem.AddResidualBlock(first.cost.get(), const_cast<ceres::LossFunction*>(loss), blocks_of_group);
    } else {
      std::vector<const ceres::CostFunction*> members;
      for (std::size_t i : group) members.push_back(residuals[i].cost.get());
      batches.push_back(std::make_unique<BatchedCost>(std::move(members), loss));
      id = problem.AddResidualBlock(batches.back().get(), nullptr, blocks_of_group);
    }
    for (std::size_t i : group) group_index[i] = group_block.size();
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
      if (f.Evaluate(params.data() + params_at[i], r.data(), nullptr))
        for (double x : r) cost += 0.5 * x * x;
      costs.emplace_back(&residuals[i].family, cost);
    }
    report.families = family_stats(costs, losses);
    snapshot->costs.reserve(costs.size());
    for (std::size_t i = 0; i < costs.size(); ++i) snapshot->costs.emplace_back(residuals[i].id, costs[i].second);
    std::sort(snapshot->costs.begin(), snapshot->costs.end());
  }
  std::optional<Eigen::Matrix<double, 6, 6>> leaving_information;
  if (leaving_predecessor && summary.IsSolutionUsable()) {
    // The constraint is relative: factors placing a single keyframe's position (GPS, position fixes) are left
    // out of its information, or the pose graph, which has its own absolute factors, would count them twice.
    const KeyframeId leaving = *free.begin();
    std::vector<ceres::ResidualBlockId> relative;
    std::vector<bool> taken(group_block.size(), false);  // a batch holds several of them
    for (std::size_t i = 0; i < residuals.size(); ++i) {
      std::set<KeyframeId> keyframes;
      bool position = false;
      for (const VariableRef& r : residuals[i].refs)
        if (r.kind == VariableRef::Kind::Keyframe) {
          keyframes.insert(r.id);
          position = position || r.block == StateBlock::Position;
        }
      if (!keyframes.count(leaving) || (keyframes.size() == 1 && position)) continue;
      if (!taken[group_index[i]]) relative.push_back(group_block[group_index[i]]);
      taken[group_index[i]] = true;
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
