#pragma once
#define LVIO_FACTOR_GRAPH_HPP_INCLUDED  // tests/test_source_api.cpp checks that no source includes this
// The sliding window's estimation problem. Everything that writes it goes through apply(Transaction): plugins
// submit theirs through PluginContext::submit and see the graph read-only; the single-item methods below are
// one-item transactions, for the host and tests. The scheduler's optimizer thread calls solve_local(). Every
// method is thread-safe.
#include <ceres/cost_function.h>
#include <ceres/manifold.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "lvio/graph_types.hpp"
#include "lvio/keyframe_state.hpp"
#include "lvio/transaction.hpp"

namespace lvio {

enum class RobustLoss { None, Huber, Cauchy };

// How a family of factors enters a solve. The weight multiplies the (robustified) cost of each of its factors,
// w·ρ(‖r‖²), and is read at solve time, so changing it takes effect at the next solve.
struct FamilyOptions {
  double weight = 1.0;
  RobustLoss loss = RobustLoss::None;
  double loss_scale = 1.0;  // the robust kernel's threshold, in the residual's own units
  bool in_local = true;     // part of the sliding-window solve
  // With graph.old_keyframes: marginalize, this family's factors on a keyframe leaving the window go into the
  // marginal prior. False (landmark observations): they stay, with that keyframe held fixed, so the prior never
  // fills in over landmarks and their plugin keeps owning them.
  bool marginalize = true;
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

// What a solve left: the states of every keyframe and variable it touched (free or held fixed) and the cost
// ½‖r‖² (before weight and loss) of each of its factors, after the solve. Immutable: plugins read it on their own
// threads while the graph goes on changing.
struct GraphSnapshot {
  std::map<KeyframeId, KeyframeState> keyframes;
  std::map<VariableId, std::vector<double>> variables;
  std::vector<std::pair<FactorId, double>> costs;  // sorted by id: a solve has ~15 000 of them

  const KeyframeState* keyframe(KeyframeId id) const {
    auto it = keyframes.find(id);
    return it == keyframes.end() ? nullptr : &it->second;
  }
  const std::vector<double>* variable(VariableId id) const {
    auto it = variables.find(id);
    return it == variables.end() ? nullptr : &it->second;
  }
  std::optional<double> cost(FactorId id) const {
    auto it = std::lower_bound(costs.begin(), costs.end(), std::make_pair(id, -HUGE_VAL));
    if (it == costs.end() || it->first != id) return std::nullopt;
    return it->second;
  }
};

// A keyframe that has left the local window, as a constraint for the keyframe pose graph: its pose relative to
// its predecessor, with the information the window gave it, that of the error e of lvio/relative_pose_factor.hpp
// ([position in `from`'s frame; rotation], m and rad).
struct WindowDeparture {
  KeyframeId from = 0, to = 0;
  Timestamp to_stamp = 0;
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
  bool information_from_window = false;  // false: the window could not give one, a weak default was used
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
  std::shared_ptr<const GraphSnapshot> snapshot;  // null when the solve did not run
  std::vector<WindowDeparture> departures;        // keyframes this solve's window left behind, oldest first
};

// What happens to keyframes that leave the local window: held fixed, their factors to the window kept (Fix), or
// folded into a linear prior on the window by the Schur complement (Marginalize).
enum class OldKeyframes { Fix, Marginalize };

struct SolverSettings {
  int window_size = 10;  // keyframes free in the local solve
  int max_iterations = 10;
  int num_threads = 1;
  bool anchor_first_keyframe = true;  // hold the first pose fixed so relative-only graphs have a gauge
  double function_tolerance = 1e-6;  // a solve stops when an iteration lowers the cost by less than this fraction
  OldKeyframes old_keyframes = OldKeyframes::Fix;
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

  // A transaction whose ids come from this graph, and applying one: whole, or not at all (std::invalid_argument
  // naming what is wrong, and the graph unchanged).
  Transaction transaction() const;
  void apply(const Transaction& tx);

  // One-item transactions. Keyframes get increasing ids; the state's id field is ignored on input.
  KeyframeId add_keyframe(const KeyframeState& initial);
  void remove_keyframe(KeyframeId id);  // drops every factor touching it
  void set_keyframe_state(const KeyframeState& state);  // state.id selects the keyframe
  // Plugin-owned variables (landmarks, gravity, extrinsics). The manifold may be null (Euclidean).
  VariableId add_variable(const std::string& label, std::vector<double> initial,
                          std::shared_ptr<ceres::Manifold> manifold = nullptr);
  void remove_variable(VariableId id);  // drops every factor touching it
  void set_variable_value(VariableId id, std::vector<double> value);
  // Holds a block constant in every solve until released.
  void set_constant(const VariableRef& ref, bool constant);
  // The factor's parameter blocks are `refs`, in order; their sizes must match the cost function's.
  FactorId add_factor(const std::string& family, std::shared_ptr<ceres::CostFunction> cost,
                      const std::vector<VariableRef>& refs);
  void remove_factor(FactorId id);

  // A global correction: the given keyframes take the given poses (their velocities turn with them), and every
  // newer keyframe moves rigidly, by `newer` (T_new = newer·T_old) if given, else as the newest of them did, so
  // the window follows without a jump; world directions (WorldFrame::Direction) turn with that rigid move. With
  // nothing in `corrected`, `newer` moves every keyframe.
  void correct_keyframes(const std::map<KeyframeId, Eigen::Isometry3d>& corrected,
                         const std::optional<Eigen::Isometry3d>& newer = std::nullopt);

  std::optional<KeyframeState> keyframe(KeyframeId id) const;
  std::optional<KeyframeState> latest_keyframe() const;
  std::vector<KeyframeState> keyframes() const;  // in id order
  std::size_t keyframe_count() const;
  std::optional<std::vector<double>> variable_value(VariableId id) const;
  std::size_t factor_count() const;
  std::size_t factor_count(const std::string& family) const;

  // The newest window_size keyframes (and any not yet solved) free, older ones their factors touch held fixed or
  // marginalized (SolverSettings::old_keyframes). Global work is the keyframe pose graph's (lvio/pose_graph.hpp).
  SolveReport solve_local();
  SolveReport last_report() const;
  // Every keyframe and variable as they are now (no factor costs): what a global correction's event carries.
  std::shared_ptr<const GraphSnapshot> snapshot() const;

  const SolverSettings& settings() const { return settings_; }

  struct Impl;  // core/src/factor_graph_impl.hpp

 private:
  SolverSettings settings_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lvio
