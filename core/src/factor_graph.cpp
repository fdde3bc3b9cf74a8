#include "lvio/factor_graph.hpp"

#include "factor_graph_impl.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>
#include <tuple>

namespace lvio {

FactorGraph::FactorGraph(SolverSettings settings) : settings_(settings), impl_(std::make_unique<Impl>()) {
  if (settings_.window_size < 1) throw std::invalid_argument("graph.window_size must be >= 1");
  if (settings_.old_keyframes == OldKeyframes::Marginalize) impl_->families.emplace(kMarginalPriorFamily, FamilyOptions{});
}
FactorGraph::~FactorGraph() = default;

void FactorGraph::register_family(const std::string& name, const FamilyOptions& defaults) {
  validate_family_options(name, defaults);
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
  validate_family_options(name, o);
  it->second = o;
}

void FactorGraph::set_family_options(const std::string& name, const FamilyOptions& options) {
  validate_family_options(name, options);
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
  Impl::KeyframeEntry e{initial, pack_state(initial), {}};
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
  unpack_state(it->second.values, s);
  return s;
}

std::optional<KeyframeState> FactorGraph::latest_keyframe() const {
  std::lock_guard lock(impl_->mutex);
  if (impl_->keyframes.empty()) return std::nullopt;
  const auto& e = impl_->keyframes.rbegin()->second;
  KeyframeState s = e.meta;
  unpack_state(e.values, s);
  return s;
}

std::vector<KeyframeState> FactorGraph::keyframes() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<KeyframeState> out;
  out.reserve(impl_->keyframes.size());
  for (const auto& [id, e] : impl_->keyframes) {
    KeyframeState s = e.meta;
    unpack_state(e.values, s);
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
  const PackedState values = pack_state(state);
  for (StateBlock b : {StateBlock::Rotation, StateBlock::Position, StateBlock::Velocity, StateBlock::AccelBias,
                       StateBlock::GyroBias}) {
    const int off = state_block_offset(b);
    if (!std::equal(values.begin() + off, values.begin() + off + state_block_size(b), it->second.values.begin() + off))
      impl_->drop_priors_touching(VariableRef::keyframe(state.id, b));
  }
  it->second.values = values;
  it->second.meta.stamp = state.stamp;
}

void FactorGraph::correct_keyframes(const std::map<KeyframeId, Eigen::Isometry3d>& corrected) {
  if (corrected.empty()) return;
  std::lock_guard solve_lock(impl_->solve_mutex);  // a local solve running now would write the old window back
  std::lock_guard lock(impl_->mutex);
  for (const auto& [id, T] : corrected)
    if (!impl_->keyframes.count(id)) throw std::invalid_argument("correct_keyframes: unknown keyframe " + std::to_string(id));
  auto pose_of = [](const Impl::KeyframeEntry& e) {
    KeyframeState s = e.meta;
    unpack_state(e.values, s);
    return s;
  };
  std::map<KeyframeId, Eigen::Isometry3d> corrections;  // C with T_new = C·T_old, per keyframe moved
  for (const auto& [id, T] : corrected) corrections[id] = T * pose_of(impl_->keyframes.at(id)).pose().inverse();
  const Eigen::Isometry3d rigid = corrections.rbegin()->second;
  for (auto it = impl_->keyframes.upper_bound(corrected.rbegin()->first); it != impl_->keyframes.end(); ++it)
    corrections[it->first] = rigid;
  for (const auto& [id, C] : corrections) {
    auto& e = impl_->keyframes.at(id);
    KeyframeState s = pose_of(e);
    s.set_pose(C * s.pose());
    s.velocity = C.linear() * s.velocity;
    e.values = pack_state(s);
  }
  impl_->move_priors(corrections);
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
  if (value != it->second.values) impl_->drop_priors_touching(VariableRef::variable(id));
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
  Impl::FactorEntry entry{family, std::move(cost), refs};
  if (impl_->behind_window(entry)) return id;  // on states no local solve frees again: nothing would use it
  impl_->insert_factor(id, std::move(entry));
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

std::shared_ptr<const GraphSnapshot> FactorGraph::snapshot() const {
  auto snap = std::make_shared<GraphSnapshot>();
  std::lock_guard lock(impl_->mutex);
  for (const auto& [id, e] : impl_->keyframes) {
    KeyframeState s = e.meta;
    unpack_state(e.values, s);
    snap->keyframes.emplace(id, s);
  }
  for (const auto& [id, v] : impl_->variables) snap->variables.emplace(id, v.values);
  return snap;
}

SolveReport FactorGraph::last_report() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->last;
}

}  // namespace lvio
