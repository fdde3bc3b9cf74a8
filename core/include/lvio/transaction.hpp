#pragma once
// A change to the factor graph, applied all at once: new keyframes, variables and factors, new values, constant
// flags and removals. Plugins change the graph only this way (PluginContext::submit); nothing reaches the graph
// before the whole transaction is applied, a transaction that fails validation there changes nothing, and one
// that is dropped unsubmitted (its plugin threw while building it) leaves nothing behind.
//
// Ids are handed out as items are added, so a factor can name a keyframe or variable of its own transaction.
// Applied in this order: keyframes, variables, values and constant flags, factors, then removals; a factor may
// not name a block the same transaction removes.
//
// The keyframe pose graph takes transactions too (PoseGraph::transaction), without keyframes or answers.
//
// A transaction can also answer keyframes: it carries the plugin's factors for a keyframe another plugin made,
// which that keyframe's solve waits for when the plugin said it would answer later (PluginContext::defer_answer).
#include <ceres/cost_function.h>
#include <ceres/manifold.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "lvio/graph_types.hpp"
#include "lvio/keyframe_state.hpp"

namespace lvio {

// The id counters of one graph, shared with the transactions that reserve ids from it.
struct GraphIds {
  std::atomic<KeyframeId> keyframe{1};
  std::atomic<VariableId> variable{1};
  std::atomic<FactorId> factor{1};
};

class Transaction {
 public:
  struct NewVariable {
    VariableId id = 0;
    std::string label;
    std::vector<double> values;
    std::shared_ptr<ceres::Manifold> manifold;  // null: Euclidean
    WorldFrame frame = WorldFrame::None;
  };
  struct NewFactor {
    FactorId id = 0;
    std::string family;
    std::shared_ptr<ceres::CostFunction> cost;
    std::vector<VariableRef> refs;  // the cost's parameter blocks, in order
  };
  struct VariableValue {
    VariableId id = 0;
    std::vector<double> values;
  };
  struct ConstantFlag {
    VariableRef ref;
    bool constant = false;
  };

  explicit Transaction(std::shared_ptr<GraphIds> ids);

  // The state's id field is ignored: the keyframe gets the returned id.
  KeyframeId add_keyframe(const KeyframeState& initial);
  VariableId add_variable(std::string label, std::vector<double> initial,
                          std::shared_ptr<ceres::Manifold> manifold = nullptr, WorldFrame frame = WorldFrame::None);
  FactorId add_factor(std::string family, std::shared_ptr<ceres::CostFunction> cost, std::vector<VariableRef> refs);
  void set_keyframe_state(const KeyframeState& state);  // state.id selects the keyframe
  void set_variable_value(VariableId id, std::vector<double> values);
  void set_constant(const VariableRef& ref, bool constant);  // until released by another transaction
  // Removing what is already gone (a factor retired behind the window) is not an error.
  void remove_factor(FactorId id);
  void remove_variable(VariableId id);  // with every factor touching it
  void remove_keyframe(KeyframeId id);  // with every factor touching it
  // This transaction holds the plugin's factors for keyframe `id` (possibly none).
  void answer(KeyframeId id);

  bool empty() const;
  const std::vector<KeyframeState>& keyframes() const { return keyframes_; }
  const std::vector<NewVariable>& variables() const { return variables_; }
  const std::vector<NewFactor>& factors() const { return factors_; }
  const std::vector<KeyframeState>& keyframe_states() const { return keyframe_states_; }
  const std::vector<VariableValue>& variable_values() const { return variable_values_; }
  const std::vector<ConstantFlag>& constant_flags() const { return constant_flags_; }
  const std::vector<FactorId>& removed_factors() const { return removed_factors_; }
  const std::vector<VariableId>& removed_variables() const { return removed_variables_; }
  const std::vector<KeyframeId>& removed_keyframes() const { return removed_keyframes_; }
  const std::vector<KeyframeId>& answers() const { return answers_; }
  // The graph whose ids it reserved: a graph applies only its own transactions.
  const GraphIds* id_source() const { return ids_.get(); }

 private:
  std::shared_ptr<GraphIds> ids_;
  std::vector<KeyframeState> keyframes_;  // with their ids
  std::vector<NewVariable> variables_;
  std::vector<NewFactor> factors_;
  std::vector<KeyframeState> keyframe_states_;
  std::vector<VariableValue> variable_values_;
  std::vector<ConstantFlag> constant_flags_;
  std::vector<FactorId> removed_factors_;
  std::vector<VariableId> removed_variables_;
  std::vector<KeyframeId> removed_keyframes_;
  std::vector<KeyframeId> answers_;
};

}  // namespace lvio
