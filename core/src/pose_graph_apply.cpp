// Changing the pose graph: the checks that its direct calls and transactions share, and transactions, which are
// checked whole under the graph's lock before any of them is applied, so they apply whole or change nothing.
#include <algorithm>
#include <set>
#include <stdexcept>

#include "pose_graph_impl.hpp"

namespace lvio {
namespace {
using Impl = PoseGraph::Impl;
const auto node_name = Impl::node_name;
}  // namespace

void Impl::store(KeyframeId id, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(T.rotation()).normalized();
  blocks[rotation_of(id)].values = {q.x(), q.y(), q.z(), q.w()};
  blocks[position_of(id)].values = {T.translation().x(), T.translation().y(), T.translation().z()};
}

Eigen::Isometry3d Impl::load(KeyframeId id) const {
  const std::vector<double>& q = blocks.at(rotation_of(id)).values;
  const std::vector<double>& p = blocks.at(position_of(id)).values;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return T;
}

void Impl::require_node(KeyframeId id, const std::string& caller) const {
  if (!nodes.count(id)) throw std::invalid_argument(caller + ": unknown " + node_name(id));
}

Impl::Block& Impl::variable(VariableId id, const std::string& caller) {
  auto it = blocks.find(VariableRef::variable(id));
  if (it == blocks.end()) throw std::invalid_argument(caller + ": unknown variable " + std::to_string(id));
  return it->second;
}

FamilyOptions& Impl::family(const std::string& name, const std::string& caller) {
  return const_cast<FamilyOptions&>(static_cast<const Impl*>(this)->family(name, caller));
}

const FamilyOptions& Impl::family(const std::string& name, const std::string& caller) const {
  auto it = families.find(name);
  if (it == families.end()) throw std::invalid_argument(caller + ": factor family '" + name + "' was never registered");
  return it->second;
}

void Impl::check_variable(const std::string& what, const std::string& label, const std::vector<double>& values,
                          const ceres::Manifold* manifold) {
  if (values.empty()) throw std::invalid_argument(what + ": variable '" + label + "' has no values");
  if (manifold && manifold->AmbientSize() != static_cast<int>(values.size()))
    throw std::invalid_argument(what + ": variable '" + label + "': manifold size does not match its values");
}

void Impl::check_factor(const std::string& what, const std::string& family_name, const ceres::CostFunction* cost,
                        const std::vector<VariableRef>& refs,
                        const std::function<std::optional<int>(const VariableRef&)>& size_of) const {
  if (!cost) throw std::invalid_argument(what + ": null cost function");
  family(family_name, what);
  const auto& sizes = cost->parameter_block_sizes();
  if (sizes.size() != refs.size())
    throw std::invalid_argument(what + ": the cost takes " + std::to_string(sizes.size()) + " blocks, got " +
                                std::to_string(refs.size()));
  for (std::size_t i = 0; i < refs.size(); ++i) {
    const VariableRef& r = refs[i];
    const std::string block = what + " block " + std::to_string(i);
    if (r.kind == VariableRef::Kind::Keyframe) {
      require_node(r.id, block);
      if (r.block != StateBlock::Rotation && r.block != StateBlock::Position)
        throw std::invalid_argument(block + ": a pose graph node has only Rotation and Position");
    }
    const std::optional<int> size = size_of(r);
    if (!size) throw std::invalid_argument(block + ": unknown or removed variable " + std::to_string(r.id));
    if (*size != sizes[i])
      throw std::invalid_argument(block + " has size " + std::to_string(*size) + ", the cost expects " +
                                  std::to_string(sizes[i]));
  }
}

std::optional<int> Impl::size_of(const VariableRef& r) const {
  auto it = blocks.find(r);
  if (it == blocks.end()) return std::nullopt;
  return static_cast<int>(it->second.values.size());
}

void Impl::remove_variable(VariableId id) {
  const VariableRef ref = VariableRef::variable(id);
  if (!blocks.erase(ref)) return;
  labels.erase(id);
  for (auto it = factors.begin(); it != factors.end();) {
    const auto& refs = it->second.refs;
    it = std::find(refs.begin(), refs.end(), ref) != refs.end() ? factors.erase(it) : std::next(it);
  }
}

Transaction PoseGraph::transaction() const { return Transaction(impl_->ids); }

void PoseGraph::apply(const Transaction& tx) {
  const std::string what = "pose graph transaction";
  if (tx.id_source() != impl_->ids.get())
    throw std::invalid_argument(what + ": it was made for another graph (use the pose graph's own transaction())");
  if (!tx.keyframes().empty() || !tx.keyframe_states().empty() || !tx.removed_keyframes().empty() ||
      !tx.answers().empty())
    throw std::invalid_argument(what + ": its nodes are the window's keyframes; it takes variables, their values "
                                       "and fixed flags, and factors");
  std::lock_guard lock(impl_->mutex);
  Impl& g = *impl_;

  // What the graph holds once the transaction is applied.
  std::map<VariableId, int> fresh;
  for (const auto& v : tx.variables()) {
    Impl::check_variable(what, v.label, v.values, v.manifold.get());
    fresh.emplace(v.id, static_cast<int>(v.values.size()));
  }
  const std::set<VariableId> removed(tx.removed_variables().begin(), tx.removed_variables().end());
  auto size_after = [&](const VariableRef& r) -> std::optional<int> {
    if (r.kind == VariableRef::Kind::Variable) {
      if (removed.count(r.id)) return std::nullopt;
      if (auto it = fresh.find(r.id); it != fresh.end()) return it->second;
    }
    return g.size_of(r);
  };
  for (const auto& v : tx.variable_values()) {
    const std::optional<int> size = size_after(VariableRef::variable(v.id));
    if (!size) throw std::invalid_argument(what + ": set_variable_value: unknown variable " + std::to_string(v.id));
    if (*size != static_cast<int>(v.values.size()))
      throw std::invalid_argument(what + ": set_variable_value: size mismatch for variable " + std::to_string(v.id));
  }
  for (const auto& c : tx.constant_flags()) {
    if (c.ref.kind == VariableRef::Kind::Keyframe)
      throw std::invalid_argument(what + ": set_constant on " + node_name(c.ref.id) +
                                  ": which nodes are fixed is the core's choice (the gauge and the window)");
    if (!size_after(c.ref)) throw std::invalid_argument(what + ": set_constant: unknown variable " + std::to_string(c.ref.id));
  }
  for (const auto& f : tx.factors())
    g.check_factor(what + ": add_factor(" + f.family + ")", f.family, f.cost.get(), f.refs, size_after);

  // Applied in the documented order (lvio/transaction.hpp); nothing below throws.
  for (const auto& v : tx.variables()) {
    g.labels.emplace(v.id, v.label);
    g.blocks.emplace(VariableRef::variable(v.id), Impl::Block{v.values, v.manifold, false, 0});
  }
  for (const auto& v : tx.variable_values()) {
    Impl::Block& b = g.blocks.at(VariableRef::variable(v.id));
    b.values = v.values;
    ++b.revision;
  }
  for (const auto& c : tx.constant_flags()) g.blocks.at(c.ref).fixed = c.constant;
  for (const auto& f : tx.factors()) g.factors.emplace(f.id, Impl::Factor{f.family, f.cost, f.refs});
  for (FactorId id : tx.removed_factors()) g.factors.erase(id);
  for (VariableId id : tx.removed_variables()) g.remove_variable(id);
}

}  // namespace lvio
