#pragma once
// The factor graph's internals, shared by its public methods (factor_graph.cpp) and its solve
// (factor_graph_solve.cpp). Everything here is guarded by `mutex` unless it says otherwise.
#include <ceres/covariance.h>
#include <ceres/problem.h>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "lvio/factor_graph.hpp"
#include "robust_loss.hpp"

namespace lvio {

extern const char* const kMarginalPriorFamily;



// One parameter block of a solve: a copy of its values, solved unlocked.
struct SolveBlock {
  std::vector<double> values;
  double* data = nullptr;  // where the solver holds it, copied back to values after the solve
  ceres::Manifold* manifold = nullptr;
  bool constant = false;
};
using SolveBlocks = std::map<VariableRef, SolveBlock>;

// The information of keyframe `id`'s pose relative to its predecessor (rotation R_predecessor, held fixed in the
// solve), in the error e of lvio/relative_pose_factor.hpp: the Gauss-Newton block of `factors` (those of its factors
// that are relative) at the solution of `problem`, conditioned on the rest of the window. It is an approximation
// of the marginal (which ceres::Covariance gives at about 90 ms per keyframe on a three-sensor window, more than
// the solve itself) that overstates what landmarks shared with other keyframes tell. Empty when the factors leave
// a direction of the pose open.
std::optional<Eigen::Matrix<double, 6, 6>> relative_information(ceres::Problem& problem,
                                                                const std::vector<ceres::ResidualBlockId>& factors,
                                                                const SolveBlocks& blocks, KeyframeId id,
                                                                const Eigen::Quaterniond& R_predecessor);

// What a departure carries when the window gave no information: 0.05 rad and 0.5 m, a weak constraint that a
// loop or GPS factor overrides.
Eigen::Matrix<double, 6, 6> default_departure_information();

// What a local solve reads of the graph, copied under the lock: the solve runs unlocked on it while plugins keep
// adding factors.
struct WindowCopy {
  struct Residual {
    FactorId id;
    int family;  // its index in family_names
    std::shared_ptr<ceres::CostFunction> cost;
    std::size_t refs_at, refs_size;  // its blocks in `refs`
  };
  std::set<KeyframeId> free;
  std::optional<Eigen::Quaterniond> leaving_predecessor;  // of the oldest free keyframe, when the window is full
  std::map<std::string, FamilyOptions> families;
  std::vector<std::string> family_names;  // the keys of `families`
  std::vector<Residual> residuals;        // in id order
  std::vector<VariableRef> refs;          // every residual's blocks, one after another
  SolveBlocks blocks;
  std::vector<VariableRef> touched;  // the keys of `blocks`, in the same order
  // Keeps manifolds alive for the unlocked solve even if a plugin removes their variable meanwhile.
  std::vector<std::shared_ptr<ceres::Manifold>> manifold_owners;
};

struct FactorGraph::Impl {
  struct KeyframeEntry {
    KeyframeState meta;
    PackedState values;
    std::set<StateBlock> constant;
  };
  struct VariableEntry {
    std::string label;
    std::vector<double> values;
    std::shared_ptr<ceres::Manifold> manifold;
    bool constant = false;
    WorldFrame frame = WorldFrame::None;
  };
  struct FactorEntry {
    std::string family;
    std::shared_ptr<ceres::CostFunction> cost;
    std::vector<VariableRef> refs;
  };

  mutable std::mutex mutex;
  std::mutex solve_mutex;  // one local solve at a time
  std::map<KeyframeId, KeyframeEntry> keyframes;
  std::map<VariableId, VariableEntry> variables;
  std::map<FactorId, FactorEntry> factors;
  std::map<std::string, FamilyOptions> families;
  std::shared_ptr<GraphIds> ids = std::make_shared<GraphIds>();
  KeyframeId first_keyframe = 0;
  KeyframeId last_local_solved = 0;  // newest keyframe any local solve has included
  SolveReport last;
  std::shared_ptr<ceres::Manifold> quaternion = std::make_shared<ceres::EigenQuaternionManifold>();

  // What applying a transaction does, item by item, once it has been validated (factor_graph_apply.cpp).
  void set_keyframe_state(const KeyframeState& state);
  void set_variable_value(VariableId id, const std::vector<double>& value);
  void set_constant(const VariableRef& ref, bool constant);

  int block_size(const VariableRef& r) const {
    if (r.kind == VariableRef::Kind::Keyframe) return state_block_size(r.block);
    return static_cast<int>(variables.at(r.id).values.size());
  }
  bool exists(const VariableRef& r) const {
    return r.kind == VariableRef::Kind::Keyframe ? keyframes.count(r.id) > 0 : variables.count(r.id) > 0;
  }
  // Which factors touch each keyframe or variable, sorted by id, with their entries (a std::map's nodes stay put).
  // A local solve gathers its factors from the window's keyframes' lists, and removing a landmark must not scan
  // every factor. Vectors, not node sets: a solve reads tens of thousands of ids, and a node walk misses the cache
  // at every step. Ids are taken when a transaction is built and applied soon after, so inserts nearly append.
  using Owner = std::pair<VariableRef::Kind, std::uint64_t>;
  struct Indexed {
    FactorId id;
    const FactorEntry* entry;
  };
  using FactorList = std::vector<Indexed>;
  std::map<Owner, FactorList> factors_of;
  // Factors on plugin variables alone (a landmark's stereo depth prior, say), by variable; they join a local solve
  // when all their variables are in it, or when those variables hang on no keyframe at all ("floating").
  std::map<VariableId, FactorList> variable_only_of;
  std::map<VariableId, int> keyframe_links;  // factors touching the variable and a keyframe, retired ones included
  std::set<FactorId> floating;
  // Factors whose keyframes are all older than this can never be in a local solve again: they are freed.
  KeyframeId retired_below = 0;

  static bool variables_only(const FactorEntry& f) {
    return std::all_of(f.refs.begin(), f.refs.end(),
                       [](const VariableRef& r) { return r.kind == VariableRef::Kind::Variable; });
  }
  bool all_unlinked(const FactorEntry& f) const {
    return std::all_of(f.refs.begin(), f.refs.end(), [&](const VariableRef& r) {
      auto it = keyframe_links.find(r.id);
      return it == keyframe_links.end() || it->second == 0;
    });
  }
  // A factor a local solve can no longer reach: on keyframes only behind the window.
  bool behind_window(const FactorEntry& f) const {
    bool any = false;
    for (const VariableRef& r : f.refs) {
      if (r.kind != VariableRef::Kind::Keyframe) continue;
      if (r.id >= retired_below) return false;
      any = true;
    }
    return any;
  }
  // The factor index (factor_graph_index.cpp).
  void link(const VariableRef& r, int delta);
  void insert_factor(FactorId id, FactorEntry entry);
  // `retiring`: the factors leave with the past, so their variables stay linked to keyframes. Ids not in the graph
  // are skipped.
  void erase_factors(const std::vector<FactorId>& ids, bool retiring = false);
  void erase_factor(FactorId id) { erase_factors({id}); }
  void drop_factors_touching(std::uint64_t id, VariableRef::Kind kind);
  // Frees the factors of keyframes that fell behind `oldest_free`, the oldest keyframe of this local solve (the
  // window only moves forward: keyframes are added newest last), and says which keyframes left, for the pose graph.
  std::vector<WindowDeparture> retire_before(KeyframeId oldest_free);
  // Slides the window to the newest keyframes and copies what its solve needs (factor_graph_gather.cpp).
  WindowCopy copy_window(const SolverSettings& settings, SolveReport& report);
  // Information of a keyframe relative to its predecessor, kept from the last full-window solve in which it was the
  // oldest free keyframe, until it leaves.
  std::map<KeyframeId, Eigen::Matrix<double, 6, 6>> window_information;

  // graph.old_keyframes: marginalize (window_marginalization.cpp). The marginal priors are factors of family
  // kMarginalPriorFamily whose cost is a MarginalPrior.
  std::set<FactorId> priors;
  std::vector<std::string> marginalization_failures;  // since the last solve reported them
  // Folds the factors on keyframes older than `oldest_free` (not yet behind the window) into a new prior.
  void marginalize_before(KeyframeId oldest_free, bool anchor_first);
  bool held_constant(const VariableRef& r, bool anchor_first) const;
  // A plugin that sets a block's value (re-initialization) discards the priors on it: they hold the old one.
  void drop_priors_touching(const VariableRef& r);
  // Keyframes moved rigidly by a global correction take their priors along, and so do world directions turned by
  // `world_rotation` (the window's, when it moved).
  void move_priors(const std::map<KeyframeId, Eigen::Isometry3d>& corrections,
                   const std::optional<Eigen::Matrix3d>& world_rotation);
};

}  // namespace lvio
