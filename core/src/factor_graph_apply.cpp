// Applying a transaction: everything is checked first, under the graph's lock, so a transaction either applies
// whole or changes nothing; then it is applied in the documented order (lvio/transaction.hpp).
#include <algorithm>
#include <set>
#include <stdexcept>

#include "factor_graph_impl.hpp"

namespace lvio {
namespace {

// What the graph will hold once the transaction is applied, for validating it before anything changes.
class After {
 public:
  After(const FactorGraph::Impl& g, const Transaction& tx) : g_(g) {
    for (const KeyframeState& k : tx.keyframes()) new_keyframes_.insert(k.id);
    for (const auto& v : tx.variables()) new_variables_.emplace(v.id, static_cast<int>(v.values.size()));
    removed_keyframes_.insert(tx.removed_keyframes().begin(), tx.removed_keyframes().end());
    removed_variables_.insert(tx.removed_variables().begin(), tx.removed_variables().end());
  }
  bool has_keyframe(KeyframeId id) const {
    return !removed_keyframes_.count(id) && (new_keyframes_.count(id) || g_.keyframes.count(id));
  }
  bool has(const VariableRef& r) const {
    if (r.kind == VariableRef::Kind::Keyframe) return has_keyframe(r.id);
    return !removed_variables_.count(r.id) && (new_variables_.count(r.id) || g_.variables.count(r.id));
  }
  int size_of(const VariableRef& r) const {
    if (r.kind == VariableRef::Kind::Keyframe) return state_block_size(r.block);
    auto it = new_variables_.find(r.id);
    return it != new_variables_.end() ? it->second : static_cast<int>(g_.variables.at(r.id).values.size());
  }

 private:
  const FactorGraph::Impl& g_;
  std::set<KeyframeId> new_keyframes_, removed_keyframes_;
  std::map<VariableId, int> new_variables_;
  std::set<VariableId> removed_variables_;
};

std::string describe(const VariableRef& r) {
  return (r.kind == VariableRef::Kind::Keyframe ? "keyframe " : "variable ") + std::to_string(r.id);
}

void validate(const FactorGraph::Impl& g, const Transaction& tx) {
  const After after(g, tx);
  for (const auto& v : tx.variables()) {
    if (v.values.empty()) throw std::invalid_argument("variable '" + v.label + "' has no values");
    if (v.manifold && v.manifold->AmbientSize() != static_cast<int>(v.values.size()))
      throw std::invalid_argument("variable '" + v.label + "': manifold size does not match its values");
    if (v.frame == WorldFrame::Direction && v.values.size() != 3)
      throw std::invalid_argument("variable '" + v.label + "': a world direction has 3 values, not " +
                                  std::to_string(v.values.size()));
  }
  for (const KeyframeState& s : tx.keyframe_states())
    if (!after.has_keyframe(s.id))
      throw std::invalid_argument("set_keyframe_state: unknown keyframe " + std::to_string(s.id));
  for (const auto& v : tx.variable_values()) {
    const VariableRef r = VariableRef::variable(v.id);
    if (!after.has(r)) throw std::invalid_argument("set_variable_value: unknown variable " + std::to_string(v.id));
    if (after.size_of(r) != static_cast<int>(v.values.size()))
      throw std::invalid_argument("set_variable_value: size mismatch for variable " + std::to_string(v.id));
  }
  for (const auto& c : tx.constant_flags())
    if (!after.has(c.ref)) throw std::invalid_argument("set_constant: unknown " + describe(c.ref));
  for (const auto& f : tx.factors()) {
    if (!f.cost) throw std::invalid_argument("add_factor: null cost function in family '" + f.family + "'");
    if (!g.families.count(f.family))
      throw std::invalid_argument("add_factor: family '" + f.family + "' was never registered");
    const auto& sizes = f.cost->parameter_block_sizes();
    if (sizes.size() != f.refs.size())
      throw std::invalid_argument("add_factor: family '" + f.family + "' cost takes " + std::to_string(sizes.size()) +
                                  " blocks, got " + std::to_string(f.refs.size()));
    for (std::size_t i = 0; i < f.refs.size(); ++i) {
      if (!after.has(f.refs[i]))
        throw std::invalid_argument("add_factor: family '" + f.family + "' refers to a removed or unknown block (" +
                                    describe(f.refs[i]) + ")");
      if (after.size_of(f.refs[i]) != sizes[i])
        throw std::invalid_argument("add_factor: family '" + f.family + "' block " + std::to_string(i) +
                                    " has size " + std::to_string(after.size_of(f.refs[i])) + ", cost expects " +
                                    std::to_string(sizes[i]));
    }
  }
}

}  // namespace

void FactorGraph::apply(const Transaction& tx) {
  if (tx.id_source() != impl_->ids.get())
    throw std::invalid_argument("transaction: it was made for another graph (use this graph's own transaction())");
  std::lock_guard lock(impl_->mutex);
  validate(*impl_, tx);
  Impl& g = *impl_;
  for (const KeyframeState& s : tx.keyframes()) {
    if (g.keyframes.empty() && g.first_keyframe == 0) g.first_keyframe = s.id;
    g.keyframes.emplace(s.id, Impl::KeyframeEntry{s, pack_state(s), {}});
  }
  for (const auto& v : tx.variables())
    g.variables.emplace(v.id, Impl::VariableEntry{v.label, v.values, v.manifold, false, v.frame});
  for (const KeyframeState& s : tx.keyframe_states()) g.set_keyframe_state(s);
  for (const auto& v : tx.variable_values()) g.set_variable_value(v.id, v.values);
  for (const auto& c : tx.constant_flags()) g.set_constant(c.ref, c.constant);
  for (const auto& f : tx.factors()) {
    Impl::FactorEntry entry{f.family, f.cost, f.refs};
    if (g.behind_window(entry)) continue;  // on states no local solve frees again: nothing would use it
    g.insert_factor(f.id, std::move(entry));
  }
  g.erase_factors(tx.removed_factors());
  for (VariableId id : tx.removed_variables()) {
    g.variables.erase(id);
    g.drop_factors_touching(id, VariableRef::Kind::Variable);
  }
  for (KeyframeId id : tx.removed_keyframes()) {
    g.keyframes.erase(id);
    g.drop_factors_touching(id, VariableRef::Kind::Keyframe);
  }
}

Transaction FactorGraph::transaction() const { return Transaction(impl_->ids); }

void FactorGraph::Impl::set_keyframe_state(const KeyframeState& state) {
  auto& e = keyframes.at(state.id);
  const PackedState values = pack_state(state);
  for (StateBlock b : {StateBlock::Rotation, StateBlock::Position, StateBlock::Velocity, StateBlock::AccelBias,
                       StateBlock::GyroBias}) {
    const int off = state_block_offset(b);
    if (!std::equal(values.begin() + off, values.begin() + off + state_block_size(b), e.values.begin() + off))
      drop_priors_touching(VariableRef::keyframe(state.id, b));
  }
  e.values = values;
  e.meta.stamp = state.stamp;
}

void FactorGraph::Impl::set_variable_value(VariableId id, const std::vector<double>& value) {
  auto& v = variables.at(id);
  if (value != v.values) drop_priors_touching(VariableRef::variable(id));
  v.values = value;
}

void FactorGraph::Impl::set_constant(const VariableRef& ref, bool constant) {
  if (ref.kind == VariableRef::Kind::Variable) {
    variables.at(ref.id).constant = constant;
  } else if (constant) {
    keyframes.at(ref.id).constant.insert(ref.block);
  } else {
    keyframes.at(ref.id).constant.erase(ref.block);
  }
}

// The single-item writes, as transactions of one item.
KeyframeId FactorGraph::add_keyframe(const KeyframeState& initial) {
  Transaction tx = transaction();
  const KeyframeId id = tx.add_keyframe(initial);
  apply(tx);
  return id;
}

void FactorGraph::remove_keyframe(KeyframeId id) {
  Transaction tx = transaction();
  tx.remove_keyframe(id);
  apply(tx);
}

void FactorGraph::set_keyframe_state(const KeyframeState& state) {
  Transaction tx = transaction();
  tx.set_keyframe_state(state);
  apply(tx);
}

VariableId FactorGraph::add_variable(const std::string& label, std::vector<double> initial,
                                     std::shared_ptr<ceres::Manifold> manifold) {
  Transaction tx = transaction();
  const VariableId id = tx.add_variable(label, std::move(initial), std::move(manifold));
  apply(tx);
  return id;
}

void FactorGraph::remove_variable(VariableId id) {
  Transaction tx = transaction();
  tx.remove_variable(id);
  apply(tx);
}

void FactorGraph::set_variable_value(VariableId id, std::vector<double> value) {
  Transaction tx = transaction();
  tx.set_variable_value(id, std::move(value));
  apply(tx);
}

void FactorGraph::set_constant(const VariableRef& ref, bool constant) {
  Transaction tx = transaction();
  tx.set_constant(ref, constant);
  apply(tx);
}

FactorId FactorGraph::add_factor(const std::string& family, std::shared_ptr<ceres::CostFunction> cost,
                                 const std::vector<VariableRef>& refs) {
  Transaction tx = transaction();
  const FactorId id = tx.add_factor(family, std::move(cost), refs);
  apply(tx);
  return id;
}

void FactorGraph::remove_factor(FactorId id) {
  Transaction tx = transaction();
  tx.remove_factor(id);
  apply(tx);
}

}  // namespace lvio
