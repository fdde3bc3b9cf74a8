#include "lvio/factor_graph.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>
#include <tuple>

namespace lvio {

bool VariableRef::operator<(const VariableRef& o) const {
  return std::tie(kind, id, block) < std::tie(o.kind, o.id, o.block);
}

namespace {

constexpr int kStateSize = 16;
constexpr int block_offset(StateBlock b) {
  switch (b) {
    case StateBlock::Rotation:
      return 0;
    case StateBlock::Position:
      return 4;
    case StateBlock::Velocity:
      return 7;
    case StateBlock::AccelBias:
      return 10;
    case StateBlock::GyroBias:
      return 13;
  }
  return 0;
}

std::array<double, kStateSize> pack(const KeyframeState& s) {
  std::array<double, kStateSize> v{};
  const Eigen::Quaterniond q = s.rotation.normalized();
  v[0] = q.x();
  v[1] = q.y();
  v[2] = q.z();
  v[3] = q.w();
  for (int i = 0; i < 3; ++i) {
    v[4 + i] = s.position[i];
    v[7 + i] = s.velocity[i];
    v[10 + i] = s.accel_bias[i];
    v[13 + i] = s.gyro_bias[i];
  }
  return v;
}

void unpack(const std::array<double, kStateSize>& v, KeyframeState& s) {
  s.rotation = Eigen::Quaterniond(v[3], v[0], v[1], v[2]).normalized();
  for (int i = 0; i < 3; ++i) {
    s.position[i] = v[4 + i];
    s.velocity[i] = v[7 + i];
    s.accel_bias[i] = v[10 + i];
    s.gyro_bias[i] = v[13 + i];
  }
}

std::unique_ptr<ceres::LossFunction> make_loss(const FamilyOptions& o) {
  ceres::LossFunction* base = nullptr;
  if (o.loss == RobustLoss::Huber) base = new ceres::HuberLoss(o.loss_scale);
  if (o.loss == RobustLoss::Cauchy) base = new ceres::CauchyLoss(o.loss_scale);
  if (o.weight == 1.0 && !base) return nullptr;
  return std::make_unique<ceres::ScaledLoss>(base, o.weight, ceres::TAKE_OWNERSHIP);
}

ceres::LinearSolverType sparse_solver() {
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE))
    return ceres::SPARSE_NORMAL_CHOLESKY;
  return ceres::DENSE_QR;
}

void check_family_options(const std::string& name, const FamilyOptions& o) {
  if (!(o.weight >= 0.0) || !std::isfinite(o.weight))
    throw std::invalid_argument("factor family '" + name + "': weight must be a finite number >= 0");
  if (o.loss != RobustLoss::None && !(o.loss_scale > 0.0))
    throw std::invalid_argument("factor family '" + name + "': loss_scale must be > 0");
}

}  // namespace

struct FactorGraph::Impl {
  struct KeyframeEntry {
    KeyframeState meta;
    std::array<double, kStateSize> values;
    std::set<StateBlock> constant;
  };
  struct VariableEntry {
    std::string label;
    std::vector<double> values;
    std::shared_ptr<ceres::Manifold> manifold;
    bool constant = false;
  };
  struct FactorEntry {
    std::string family;
    std::shared_ptr<ceres::CostFunction> cost;
    std::vector<VariableRef> refs;
  };

  mutable std::mutex mutex;
  std::mutex solve_mutex;  // local and global solves run on different threads; one at a time
  std::map<KeyframeId, KeyframeEntry> keyframes;
  std::map<VariableId, VariableEntry> variables;
  std::map<FactorId, FactorEntry> factors;
  std::map<std::string, FamilyOptions> families;
  KeyframeId next_keyframe = 1;
  VariableId next_variable = 1;
  FactorId next_factor = 1;
  KeyframeId first_keyframe = 0;
  KeyframeId last_local_solved = 0;  // newest keyframe any local solve has included
  SolveReport last;
  std::shared_ptr<ceres::Manifold> quaternion = std::make_shared<ceres::EigenQuaternionManifold>();

  int block_size(const VariableRef& r) const {
    if (r.kind == VariableRef::Kind::Keyframe) return state_block_size(r.block);
    return static_cast<int>(variables.at(r.id).values.size());
  }
  bool exists(const VariableRef& r) const {
    return r.kind == VariableRef::Kind::Keyframe ? keyframes.count(r.id) > 0 : variables.count(r.id) > 0;
  }
  // Which factors touch each keyframe or variable: removing a landmark must not scan every factor (a keyframe
  // retires hundreds of them).
  using Owner = std::pair<VariableRef::Kind, std::uint64_t>;
  std::map<Owner, std::set<FactorId>> factors_of;

  void insert_factor(FactorId id, FactorEntry entry) {
    for (const VariableRef& r : entry.refs) factors_of[{r.kind, r.id}].insert(id);
    factors.emplace(id, std::move(entry));
  }
  void erase_factor(FactorId id) {
    auto it = factors.find(id);
    if (it == factors.end()) return;
    for (const VariableRef& r : it->second.refs) {
      auto owner = factors_of.find({r.kind, r.id});
      if (owner == factors_of.end()) continue;
      owner->second.erase(id);
      if (owner->second.empty()) factors_of.erase(owner);
    }
    factors.erase(it);
  }
  void drop_factors_touching(std::uint64_t id, VariableRef::Kind kind) {
    auto owner = factors_of.find({kind, id});
    if (owner == factors_of.end()) return;
    const std::set<FactorId> ids = owner->second;  // erase_factor edits the index
    for (FactorId f : ids) erase_factor(f);
  }
};

FactorGraph::FactorGraph(SolverSettings settings) : settings_(settings), impl_(std::make_unique<Impl>()) {
  if (settings_.window_size < 1) throw std::invalid_argument("graph.window_size must be >= 1");
}
FactorGraph::~FactorGraph() = default;

void FactorGraph::register_family(const std::string& name, const FamilyOptions& defaults) {
  check_family_options(name, defaults);
  std::lock_guard lock(impl_->mutex);
  impl_->families.emplace(name, defaults);
}

bool FactorGraph::has_family(const std::string& name) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->families.count(name) > 0;
}

void FactorGraph::set_family_weight(const std::string& name, double weight) {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->families.find(name);
  if (it == impl_->families.end()) throw std::invalid_argument("unknown factor family '" + name + "'");
  FamilyOptions o = it->second;
  o.weight = weight;
  check_family_options(name, o);
  it->second = o;
}

void FactorGraph::set_family_options(const std::string& name, const FamilyOptions& options) {
  check_family_options(name, options);
  std::lock_guard lock(impl_->mutex);
  impl_->families[name] = options;
}

FamilyOptions FactorGraph::family_options(const std::string& name) const {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->families.find(name);
  if (it == impl_->families.end()) throw std::invalid_argument("unknown factor family '" + name + "'");
  return it->second;
}

std::vector<std::string> FactorGraph::family_names() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<std::string> names;
  for (const auto& [name, _] : impl_->families) names.push_back(name);
  return names;
}

KeyframeId FactorGraph::add_keyframe(const KeyframeState& initial) {
  std::lock_guard lock(impl_->mutex);
  const KeyframeId id = impl_->next_keyframe++;
  if (impl_->keyframes.empty() && impl_->first_keyframe == 0) impl_->first_keyframe = id;
  Impl::KeyframeEntry e{initial, pack(initial), {}};
  e.meta.id = id;
  impl_->keyframes.emplace(id, std::move(e));
  return id;
}

void FactorGraph::remove_keyframe(KeyframeId id) {
  std::lock_guard lock(impl_->mutex);
  impl_->keyframes.erase(id);
  impl_->drop_factors_touching(id, VariableRef::Kind::Keyframe);
}

std::optional<KeyframeState> FactorGraph::keyframe(KeyframeId id) const {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->keyframes.find(id);
  if (it == impl_->keyframes.end()) return std::nullopt;
  KeyframeState s = it->second.meta;
  unpack(it->second.values, s);
  return s;
}

std::optional<KeyframeState> FactorGraph::latest_keyframe() const {
  std::lock_guard lock(impl_->mutex);
  if (impl_->keyframes.empty()) return std::nullopt;
  const auto& e = impl_->keyframes.rbegin()->second;
  KeyframeState s = e.meta;
  unpack(e.values, s);
  return s;
}

std::vector<KeyframeState> FactorGraph::keyframes() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<KeyframeState> out;
  out.reserve(impl_->keyframes.size());
  for (const auto& [id, e] : impl_->keyframes) {
    KeyframeState s = e.meta;
    unpack(e.values, s);
    out.push_back(s);
  }
  return out;
}

std::size_t FactorGraph::keyframe_count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->keyframes.size();
}

void FactorGraph::set_keyframe_state(const KeyframeState& state) {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->keyframes.find(state.id);
  if (it == impl_->keyframes.end()) throw std::invalid_argument("set_keyframe_state: unknown keyframe");
  it->second.values = pack(state);
  it->second.meta.stamp = state.stamp;
}

VariableId FactorGraph::add_variable(const std::string& label, std::vector<double> initial,
                                     std::shared_ptr<ceres::Manifold> manifold) {
  if (initial.empty()) throw std::invalid_argument("variable '" + label + "' has no values");
  if (manifold && manifold->AmbientSize() != static_cast<int>(initial.size()))
    throw std::invalid_argument("variable '" + label + "': manifold size does not match its values");
  std::lock_guard lock(impl_->mutex);
  const VariableId id = impl_->next_variable++;
  impl_->variables.emplace(id, Impl::VariableEntry{label, std::move(initial), std::move(manifold), false});
  return id;
}

void FactorGraph::remove_variable(VariableId id) {
  std::lock_guard lock(impl_->mutex);
  impl_->variables.erase(id);
  impl_->drop_factors_touching(id, VariableRef::Kind::Variable);
}

std::optional<std::vector<double>> FactorGraph::variable_value(VariableId id) const {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->variables.find(id);
  if (it == impl_->variables.end()) return std::nullopt;
  return it->second.values;
}

void FactorGraph::set_variable_value(VariableId id, std::vector<double> value) {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->variables.find(id);
  if (it == impl_->variables.end()) throw std::invalid_argument("set_variable_value: unknown variable");
  if (value.size() != it->second.values.size())
    throw std::invalid_argument("set_variable_value: size mismatch for '" + it->second.label + "'");
  it->second.values = std::move(value);
}

void FactorGraph::set_constant(const VariableRef& ref, bool constant) {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->exists(ref)) throw std::invalid_argument("set_constant: unknown keyframe or variable");
  if (ref.kind == VariableRef::Kind::Variable) {
    impl_->variables.at(ref.id).constant = constant;
  } else if (constant) {
    impl_->keyframes.at(ref.id).constant.insert(ref.block);
  } else {
    impl_->keyframes.at(ref.id).constant.erase(ref.block);
  }
}

FactorId FactorGraph::add_factor(const std::string& family, std::shared_ptr<ceres::CostFunction> cost,
                                 const std::vector<VariableRef>& refs) {
  if (!cost) throw std::invalid_argument("add_factor: null cost function in family '" + family + "'");
  std::lock_guard lock(impl_->mutex);
  if (!impl_->families.count(family))
    throw std::invalid_argument("add_factor: family '" + family + "' was never registered");
  const auto& sizes = cost->parameter_block_sizes();
  if (sizes.size() != refs.size())
    throw std::invalid_argument("add_factor: family '" + family + "' cost takes " + std::to_string(sizes.size()) +
                                " blocks, got " + std::to_string(refs.size()));
  for (std::size_t i = 0; i < refs.size(); ++i) {
    if (!impl_->exists(refs[i]))
      throw std::invalid_argument("add_factor: family '" + family + "' refers to a removed or unknown block");
    if (impl_->block_size(refs[i]) != sizes[i])
      throw std::invalid_argument("add_factor: family '" + family + "' block " + std::to_string(i) + " has size " +
                                  std::to_string(impl_->block_size(refs[i])) + ", cost expects " +
                                  std::to_string(sizes[i]));
  }
  const FactorId id = impl_->next_factor++;
  impl_->insert_factor(id, Impl::FactorEntry{family, std::move(cost), refs});
  return id;
}

void FactorGraph::remove_factor(FactorId id) {
  std::lock_guard lock(impl_->mutex);
  impl_->erase_factor(id);
}

std::size_t FactorGraph::factor_count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->factors.size();
}

std::size_t FactorGraph::factor_count(const std::string& family) const {
  std::lock_guard lock(impl_->mutex);
  return static_cast<std::size_t>(std::count_if(impl_->factors.begin(), impl_->factors.end(),
                                                [&](const auto& f) { return f.second.family == family; }));
}

SolveReport FactorGraph::solve_local() { return solve(false); }
SolveReport FactorGraph::solve_global() { return solve(true); }

SolveReport FactorGraph::last_report() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->last;
}

SolveReport FactorGraph::solve(bool global) {
  std::lock_guard solve_lock(impl_->solve_mutex);
  const auto start = std::chrono::steady_clock::now();

  // 1. Snapshot, under the lock, everything this solve reads; the solve itself runs unlocked on copies so
  //    plugins keep adding factors meanwhile.
  struct Block {
    std::vector<double> values;
    ceres::Manifold* manifold = nullptr;
    bool constant = false;
  };
  struct Residual {
    std::string family;
    std::shared_ptr<ceres::CostFunction> cost;
    std::vector<VariableRef> refs;
  };
  std::map<VariableRef, Block> blocks;
  std::vector<Residual> residuals;
  std::map<std::string, FamilyOptions> families;
  std::set<KeyframeId> free;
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
      if (!global && n >= settings_.window_size && it->first <= impl_->last_local_solved) break;
      free.insert(it->first);
    }
    if (!global && !impl_->keyframes.empty()) impl_->last_local_solved = impl_->keyframes.rbegin()->first;

    auto wanted = [&](const Impl::FactorEntry& f) {
      const FamilyOptions& o = families.at(f.family);
      if (o.weight == 0.0 || !(global ? o.in_global : o.in_local)) return false;
      if (global) return true;
      return std::any_of(f.refs.begin(), f.refs.end(), [&](const VariableRef& r) {
        return r.kind == VariableRef::Kind::Keyframe && free.count(r.id);
      });
    };
    std::set<VariableRef> touched;
    for (const auto& [id, f] : impl_->factors) {
      if (!wanted(f)) continue;
      residuals.push_back({f.family, f.cost, f.refs});
      touched.insert(f.refs.begin(), f.refs.end());
    }
    // Factors on plugin variables alone (priors on landmarks, say) join when their variables are in the solve,
    // or when those variables hang on no keyframe at all.
    if (!global) {
      auto variables_only = [](const Impl::FactorEntry& f) {
        return std::all_of(f.refs.begin(), f.refs.end(),
                           [](const VariableRef& r) { return r.kind == VariableRef::Kind::Variable; });
      };
      std::set<VariableRef> on_keyframes;
      for (const auto& [id, f] : impl_->factors)
        if (!variables_only(f)) on_keyframes.insert(f.refs.begin(), f.refs.end());
      std::vector<const Impl::FactorEntry*> extra;
      for (const auto& [id, f] : impl_->factors) {
        const FamilyOptions& o = families.at(f.family);
        if (o.weight == 0.0 || !o.in_local || !variables_only(f)) continue;
        const bool all_touched =
            std::all_of(f.refs.begin(), f.refs.end(), [&](const VariableRef& r) { return touched.count(r); });
        const bool floating =
            std::none_of(f.refs.begin(), f.refs.end(), [&](const VariableRef& r) { return on_keyframes.count(r); });
        if (all_touched || floating) extra.push_back(&f);
      }
      for (const auto* f : extra) {
        residuals.push_back({f->family, f->cost, f->refs});
        touched.insert(f->refs.begin(), f->refs.end());
      }
    }
    for (const VariableRef& r : touched) {
      Block b;
      if (r.kind == VariableRef::Kind::Keyframe) {
        const auto& kf = impl_->keyframes.at(r.id);
        const int off = block_offset(r.block);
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
    report.message = "nothing to solve";
    return report;
  }

  // 2. Build and solve. Weights and robust kernels are attached here, from the families' current options.
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (auto& [r, b] : blocks) {
    problem.AddParameterBlock(b.values.data(), static_cast<int>(b.values.size()), b.manifold);
    if (b.constant) problem.SetParameterBlockConstant(b.values.data());
  }
  std::map<std::string, std::unique_ptr<ceres::LossFunction>> losses;
  for (const auto& [name, o] : families) losses.emplace(name, make_loss(o));
  std::vector<std::pair<std::string, ceres::ResidualBlockId>> ids;
  for (const Residual& res : residuals) {
    std::vector<double*> params;
    for (const VariableRef& r : res.refs) params.push_back(blocks.at(r).values.data());
    ids.emplace_back(res.family, problem.AddResidualBlock(res.cost.get(), losses.at(res.family).get(), params));
  }

  ceres::Solver::Options options;
  options.linear_solver_type = sparse_solver();
  options.max_num_iterations = settings_.max_iterations;
  options.function_tolerance = settings_.function_tolerance;
  options.num_threads = settings_.num_threads;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  report.ran = true;
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.iterations = static_cast<int>(summary.iterations.size());
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.message = summary.message;

  // 3. Per-family residual statistics at the solution.
  double total_weighted = 0;
  for (const auto& [family, id] : ids) {
    double cost = 0, weighted = 0;
    problem.EvaluateResidualBlock(id, false, &cost, nullptr, nullptr);
    problem.EvaluateResidualBlock(id, true, &weighted, nullptr, nullptr);
    FamilyStats& s = report.families[family];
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
  report.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  // 4. Write back what is still there and was free. An unusable solution leaves the graph as it was.
  std::lock_guard lock(impl_->mutex);
  if (summary.IsSolutionUsable()) {
    for (const auto& [r, b] : blocks) {
      if (b.constant || !impl_->exists(r)) continue;
      if (r.kind == VariableRef::Kind::Keyframe) {
        auto& kf = impl_->keyframes.at(r.id);
        std::copy(b.values.begin(), b.values.end(), kf.values.begin() + block_offset(r.block));
      } else {
        impl_->variables.at(r.id).values = b.values;
      }
    }
  } else {
    report.message = "solution unusable: " + report.message;
  }
  impl_->last = report;
  return report;
}

}  // namespace lvio
