#pragma once
// The one way anything writes the estimation problem. Plugins add keyframes, variables and factors here; the
// scheduler's optimizer threads call solve_*(). Every method is thread-safe.
#include <ceres/ceres.h>

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "lvio/keyframe_state.hpp"

namespace lvio {

using VariableId = std::uint64_t;
using FactorId = std::uint64_t;

// A parameter block a factor touches: one block of a keyframe state, or a plugin-owned variable.
struct VariableRef {
  enum class Kind { Keyframe, Variable } kind = Kind::Variable;
  std::uint64_t id = 0;
  StateBlock block = StateBlock::Position;

  static VariableRef keyframe(KeyframeId kf, StateBlock b) { return {Kind::Keyframe, kf, b}; }
  static VariableRef variable(VariableId v) { return {Kind::Variable, v, StateBlock::Position}; }
  bool operator<(const VariableRef& o) const;
  bool operator==(const VariableRef& o) const { return kind == o.kind && id == o.id && block == o.block; }
};

enum class RobustLoss { None, Huber, Cauchy };

// How a family of factors enters a solve. The weight multiplies the (robustified) cost of each of its factors,
// w·ρ(‖r‖²), and is read at solve time, so changing it takes effect at the next solve.
struct FamilyOptions {
  double weight = 1.0;
  RobustLoss loss = RobustLoss::None;
  double loss_scale = 1.0;  // the robust kernel's threshold, in the residual's own units
  bool in_local = true;     // part of the sliding-window solve
  bool in_global = false;   // part of the global pose-graph solve
};

// Residual statistics of one family after a solve. Costs are ½‖r‖² before weight and loss; the chi² share is
// the family's part of the total weighted, robustified cost.
struct FamilyStats {
  int count = 0;
  double mean_cost = 0;
  double max_cost = 0;
  double weighted_cost = 0;
  double chi2_share = 0;
};

struct SolveReport {
  bool ran = false;  // false when there was nothing to solve
  bool converged = false;
  int iterations = 0;
  double initial_cost = 0;
  double final_cost = 0;
  double solve_ms = 0;
  std::vector<KeyframeId> free_keyframes;
  std::map<std::string, FamilyStats> families;
  std::string message;
};

struct SolverSettings {
  int window_size = 10;  // keyframes free in the local solve
  int max_iterations = 10;
  int num_threads = 1;
  bool anchor_first_keyframe = true;  // hold the first pose fixed so relative-only graphs have a gauge
  double function_tolerance = 1e-6;  // a solve stops when an iteration lowers the cost by less than this fraction
};

class FactorGraph {
 public:
  explicit FactorGraph(SolverSettings settings = {});
  ~FactorGraph();
  FactorGraph(const FactorGraph&) = delete;
  FactorGraph& operator=(const FactorGraph&) = delete;

  // Families: registering twice keeps the first options (so the YAML override applied first wins).
  void register_family(const std::string& name, const FamilyOptions& defaults);
  bool has_family(const std::string& name) const;
  void set_family_weight(const std::string& name, double weight);
  void set_family_options(const std::string& name, const FamilyOptions& options);
  FamilyOptions family_options(const std::string& name) const;
  std::vector<std::string> family_names() const;

  // Keyframes get increasing ids; the state's id field is ignored on input.
  KeyframeId add_keyframe(const KeyframeState& initial);
  void remove_keyframe(KeyframeId id);  // drops every factor touching it
  std::optional<KeyframeState> keyframe(KeyframeId id) const;
  std::optional<KeyframeState> latest_keyframe() const;
  std::vector<KeyframeState> keyframes() const;  // in id order
  std::size_t keyframe_count() const;
  void set_keyframe_state(const KeyframeState& state);  // state.id selects the keyframe

  // Plugin-owned variables (landmarks, gravity, extrinsics). The manifold may be null (Euclidean).
  VariableId add_variable(const std::string& label, std::vector<double> initial,
                          std::shared_ptr<ceres::Manifold> manifold = nullptr);
  void remove_variable(VariableId id);  // drops every factor touching it
  std::optional<std::vector<double>> variable_value(VariableId id) const;
  void set_variable_value(VariableId id, std::vector<double> value);

  // Holds a block constant in every solve until released.
  void set_constant(const VariableRef& ref, bool constant);

  // The factor's parameter blocks are `refs`, in order; their sizes must match the cost function's.
  FactorId add_factor(const std::string& family, std::shared_ptr<ceres::CostFunction> cost,
                      const std::vector<VariableRef>& refs);
  void remove_factor(FactorId id);
  std::size_t factor_count() const;
  std::size_t factor_count(const std::string& family) const;

  // Local: the newest window_size keyframes (and any not yet solved) free, older ones their factors touch held
  // fixed.
  SolveReport solve_local();
  // Global: every keyframe, only families with in_global set.
  SolveReport solve_global();
  SolveReport last_report() const;

  const SolverSettings& settings() const { return settings_; }

 private:
  struct Impl;
  SolveReport solve(bool global);
  SolverSettings settings_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lvio
