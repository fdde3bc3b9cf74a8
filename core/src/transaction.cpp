#include "lvio/transaction.hpp"

#include <stdexcept>

namespace lvio {

Transaction::Transaction(std::shared_ptr<GraphIds> ids) : ids_(std::move(ids)) {
  if (!ids_) throw std::invalid_argument("Transaction: no id source");
}

KeyframeId Transaction::add_keyframe(const KeyframeState& initial) {
  KeyframeState s = initial;
  s.id = ids_->keyframe++;
  keyframes_.push_back(s);
  return s.id;
}

VariableId Transaction::add_variable(std::string label, std::vector<double> initial,
                                     std::shared_ptr<ceres::Manifold> manifold, WorldFrame frame) {
  const VariableId id = ids_->variable++;
  variables_.push_back({id, std::move(label), std::move(initial), std::move(manifold), frame});
  return id;
}

FactorId Transaction::add_factor(std::string family, std::shared_ptr<ceres::CostFunction> cost,
                                 std::vector<VariableRef> refs) {
  const FactorId id = ids_->factor++;
  factors_.push_back({id, std::move(family), std::move(cost), std::move(refs)});
  return id;
}

void Transaction::set_keyframe_state(const KeyframeState& state) { keyframe_states_.push_back(state); }

void Transaction::set_variable_value(VariableId id, std::vector<double> values) {
  variable_values_.push_back({id, std::move(values)});
}

void Transaction::set_constant(const VariableRef& ref, bool constant) { constant_flags_.push_back({ref, constant}); }
void Transaction::remove_factor(FactorId id) { removed_factors_.push_back(id); }
void Transaction::remove_variable(VariableId id) { removed_variables_.push_back(id); }
void Transaction::remove_keyframe(KeyframeId id) { removed_keyframes_.push_back(id); }
void Transaction::answer(KeyframeId id) { answers_.push_back(id); }

bool Transaction::empty() const {
  return keyframes_.empty() && variables_.empty() && factors_.empty() && keyframe_states_.empty() &&
         variable_values_.empty() && constant_flags_.empty() && removed_factors_.empty() &&
         removed_variables_.empty() && removed_keyframes_.empty() && answers_.empty();
}

}  // namespace lvio
