#include "lvio/pose_graph.hpp"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include "pose_graph_impl.hpp"
#include "robust_loss.hpp"

namespace lvio {

namespace {
using Impl = PoseGraph::Impl;
const auto node_name = Impl::node_name;
const auto rotation_of = Impl::rotation_of;
const auto position_of = Impl::position_of;
}  // namespace

PoseGraph::PoseGraph(PoseGraphSettings settings) : settings_(settings), impl_(std::make_unique<Impl>()) {
  if (settings_.max_iterations < 1) throw std::invalid_argument("pose_graph.max_iterations must be >= 1");
  if (settings_.num_threads < 1) throw std::invalid_argument("pose_graph.num_threads must be >= 1");
  if (!(settings_.function_tolerance > 0)) throw std::invalid_argument("pose_graph.function_tolerance must be > 0");
}
PoseGraph::~PoseGraph() = default;

void PoseGraph::register_family(const std::string& name, const FamilyOptions& options) {
  validate_family_options(name, options);
  std::lock_guard lock(impl_->mutex);
  impl_->families.emplace(name, options);
}

bool PoseGraph::has_family(const std::string& name) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->families.count(name) > 0;
}

void PoseGraph::set_family_weight(const std::string& name, double weight) {
  std::lock_guard lock(impl_->mutex);
  FamilyOptions& o = impl_->family(name, "set_family_weight");
  FamilyOptions changed = o;
  changed.weight = weight;
  validate_family_options(name, changed);
  o = changed;
}

void PoseGraph::set_family_options(const std::string& name, const FamilyOptions& options) {
  validate_family_options(name, options);
  std::lock_guard lock(impl_->mutex);
  impl_->families[name] = options;
}

FamilyOptions PoseGraph::family_options(const std::string& name) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->family(name, "family_options");
}

void PoseGraph::add_node(KeyframeId id, Timestamp stamp, const Eigen::Isometry3d& T_world_body) {
  if (!T_world_body.matrix().allFinite())
    throw std::invalid_argument("add_node: " + node_name(id) + " has a non-finite pose");
  std::lock_guard lock(impl_->mutex);
  if (!impl_->nodes.emplace(id, stamp).second)
    throw std::invalid_argument("add_node: " + node_name(id) + " already exists");
  impl_->blocks[rotation_of(id)].manifold = impl_->quaternion;
  impl_->store(id, T_world_body);
}

bool PoseGraph::has_node(KeyframeId id) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->nodes.count(id) > 0;
}

std::optional<Eigen::Isometry3d> PoseGraph::pose(KeyframeId id) const {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->nodes.count(id)) return std::nullopt;
  return impl_->load(id);
}

std::size_t PoseGraph::node_count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->nodes.size();
}

std::vector<PoseGraphNode> PoseGraph::nodes() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<PoseGraphNode> out;
  out.reserve(impl_->nodes.size());
  for (const auto& [id, stamp] : impl_->nodes)
    out.push_back({id, stamp, impl_->load(id), impl_->blocks.at(rotation_of(id)).fixed});
  return out;
}

void PoseGraph::set_pose(KeyframeId id, const Eigen::Isometry3d& T_world_body) {
  if (!T_world_body.matrix().allFinite())
    throw std::invalid_argument("set_pose: " + node_name(id) + " given a non-finite pose");
  std::lock_guard lock(impl_->mutex);
  impl_->require_node(id, "set_pose");
  impl_->store(id, T_world_body);
  for (const VariableRef& r : {rotation_of(id), position_of(id)}) ++impl_->blocks.at(r).revision;
}

void PoseGraph::set_fixed(KeyframeId id, bool fixed) {
  std::lock_guard lock(impl_->mutex);
  impl_->require_node(id, "set_fixed");
  for (const VariableRef& r : {rotation_of(id), position_of(id)}) impl_->blocks.at(r).fixed = fixed;
}

VariableId PoseGraph::add_variable(const std::string& label, std::vector<double> initial,
                                   std::shared_ptr<ceres::Manifold> manifold) {
  Impl::check_variable("add_variable", label, initial, manifold.get());
  std::lock_guard lock(impl_->mutex);
  const VariableId id = impl_->ids->variable++;
  impl_->labels.emplace(id, label);
  impl_->blocks.emplace(VariableRef::variable(id), Impl::Block{std::move(initial), std::move(manifold), false, 0});
  return id;
}

std::optional<std::vector<double>> PoseGraph::variable_value(VariableId id) const {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->blocks.find(VariableRef::variable(id));
  if (it == impl_->blocks.end()) return std::nullopt;
  return it->second.values;
}

void PoseGraph::set_variable_value(VariableId id, std::vector<double> value) {
  std::lock_guard lock(impl_->mutex);
  Impl::Block& v = impl_->variable(id, "set_variable_value");
  if (value.size() != v.values.size())
    throw std::invalid_argument("set_variable_value: size mismatch for '" + impl_->labels.at(id) + "'");
  v.values = std::move(value);
  ++v.revision;
}

void PoseGraph::set_variable_fixed(VariableId id, bool fixed) {
  std::lock_guard lock(impl_->mutex);
  impl_->variable(id, "set_variable_fixed").fixed = fixed;
}

namespace {

// add_relative's factor, checked: distinct nodes, a finite T_a_b, an information matrix with a square root.
Transaction::NewFactor relative_factor(const std::string& family, KeyframeId a, KeyframeId b,
                                       const Eigen::Isometry3d& T_a_b, const Matrix6d& information) {
  const std::string what = "add_relative(" + family + ", " + node_name(a) + " -> " + node_name(b) + ")";
  if (a == b) throw std::invalid_argument(what + ": both ends are the same node");
  if (!T_a_b.matrix().allFinite()) throw std::invalid_argument(what + ": T_a_b has non-finite entries");
  Matrix6d L;
  try {
    L = sqrt_information(information);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(what + ": " + e.what());
  }
  return {0, family, std::make_shared<RelativePoseFactor>(T_a_b, L),
          {rotation_of(a), position_of(a), rotation_of(b), position_of(b)}};
}

}  // namespace

FactorId PoseGraph::add_relative(const std::string& family, KeyframeId a, KeyframeId b, const Eigen::Isometry3d& T_a_b,
                                 const Matrix6d& information) {
  Transaction::NewFactor f = relative_factor(family, a, b, T_a_b, information);
  return add_factor(family, std::move(f.cost), f.refs);
}

FactorId add_relative(Transaction& tx, const std::string& family, KeyframeId a, KeyframeId b,
                      const Eigen::Isometry3d& T_a_b, const Matrix6d& information) {
  Transaction::NewFactor f = relative_factor(family, a, b, T_a_b, information);
  return tx.add_factor(family, std::move(f.cost), std::move(f.refs));
}

FactorId PoseGraph::add_factor(const std::string& family, std::shared_ptr<ceres::CostFunction> cost,
                               const std::vector<VariableRef>& refs) {
  std::lock_guard lock(impl_->mutex);
  impl_->check_factor("add_factor(" + family + ")", family, cost.get(), refs,
                      [this](const VariableRef& r) { return impl_->size_of(r); });
  const FactorId id = impl_->ids->factor++;
  impl_->factors.emplace(id, Impl::Factor{family, std::move(cost), refs});
  return id;
}

bool PoseGraph::remove_factor(FactorId id) {
  std::lock_guard lock(impl_->mutex);
  return impl_->factors.erase(id) > 0;
}

std::size_t PoseGraph::factor_count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->factors.size();
}

std::size_t PoseGraph::factor_count(const std::string& family) const {
  std::lock_guard lock(impl_->mutex);
  return static_cast<std::size_t>(std::count_if(impl_->factors.begin(), impl_->factors.end(),
                                                [&](const auto& f) { return f.second.family == family; }));
}

PoseGraph::Result PoseGraph::solve() {
  std::lock_guard solve_lock(impl_->solve_mutex);
  const auto start = std::chrono::steady_clock::now();

  // 1. Snapshot what the solve reads; it runs unlocked on these copies (std::map keeps their addresses), so
  //    factors and nodes keep arriving meanwhile.
  std::map<VariableRef, Impl::Block> blocks;
  std::vector<Impl::Factor> factors;
  std::map<std::string, FamilyOptions> families;
  {
    std::lock_guard lock(impl_->mutex);
    families = impl_->families;
    factors.reserve(impl_->factors.size());
    for (const auto& [id, f] : impl_->factors) {
      if (families.at(f.family).weight == 0.0) continue;
      factors.push_back(f);
      for (const VariableRef& r : f.refs) blocks.emplace(r, impl_->blocks.at(r));
    }
  }
  Result result;
  if (factors.empty()) {
    result.message = "nothing to solve";
    return result;
  }

  // 2. Build and solve, each family's weight and kernel from its current options.
  ceres::Problem problem(borrowing_problem_options());
  for (auto& [r, b] : blocks) {
    problem.AddParameterBlock(b.values.data(), static_cast<int>(b.values.size()), b.manifold.get());
    if (b.fixed) problem.SetParameterBlockConstant(b.values.data());
  }
  const auto losses = family_losses(families);
  std::vector<std::pair<std::string, ceres::ResidualBlockId>> ids;
  ids.reserve(factors.size());
  std::vector<double*> params;
  for (const Impl::Factor& f : factors) {
    params.clear();
    for (const VariableRef& r : f.refs) params.push_back(blocks.at(r).values.data());
    ids.emplace_back(f.family, problem.AddResidualBlock(f.cost.get(), losses.at(f.family).get(), params));
  }

  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(settings_.max_iterations, settings_.function_tolerance, settings_.num_threads), &problem,
               &summary);

  result.ran = true;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.message = summary.message;
  result.families = family_stats(problem, ids, losses);

  // 3. Write back free blocks nobody set or fixed while the solve ran. An unusable solution writes nothing.
  std::lock_guard lock(impl_->mutex);
  if (!summary.IsSolutionUsable()) {
    result.message = "solution unusable: " + result.message;
  } else {
    for (const auto& [r, b] : blocks) {
      auto it = impl_->blocks.find(r);  // a transaction may have removed the variable meanwhile
      if (it == impl_->blocks.end()) continue;
      Impl::Block& live = it->second;
      if (b.fixed || live.fixed || live.revision != b.revision) continue;
      live.values = b.values;
      if (r.kind == VariableRef::Kind::Keyframe) result.corrected[r.id] = Eigen::Isometry3d::Identity();
    }
    for (auto& [id, T] : result.corrected) T = impl_->load(id);
  }
  result.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace lvio
