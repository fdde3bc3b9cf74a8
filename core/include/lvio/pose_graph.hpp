#pragma once
// Every keyframe's pose, for global work (loop closure, GPS in a global frame, segmented pose graphs): nodes
// tied by relative-pose constraints (the sliding window's estimate of consecutive keyframes, loops) and by any
// other factor on node poses a plugin adds (GPS positions, with plugin variables such as an alignment). It is
// solved alone: reprojection and lidar point factors never enter it, so a solve over thousands of keyframes
// stays cheap. Factors hold their whitened residual only; each family's weight and robust kernel are attached
// at solve time. Every method is thread-safe.
#include <ceres/cost_function.h>
#include <ceres/manifold.h>

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lvio/factor_graph.hpp"
#include "lvio/keyframe_state.hpp"
#include "lvio/relative_pose_factor.hpp"
#include "lvio/transaction.hpp"

namespace lvio {

struct PoseGraphSettings {
  int max_iterations = 50;
  double function_tolerance = 1e-6;  // a solve stops when an iteration lowers the cost by less than this fraction
  int num_threads = 1;
};

struct PoseGraphNode {
  KeyframeId id = 0;
  Timestamp stamp = 0;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  bool fixed = false;
};

class PoseGraph {
 public:
  struct Result {
    bool ran = false;  // false when no factor was in the solve
    bool converged = false;
    int iterations = 0;
    double initial_cost = 0;
    double final_cost = 0;
    double solve_ms = 0;
    // The nodes this solve moved and wrote back: free ones, not set_pose()d or fixed while it ran.
    std::map<KeyframeId, Eigen::Isometry3d> corrected;
    std::map<std::string, FamilyStats> families;
    std::string message;
  };

  explicit PoseGraph(PoseGraphSettings settings = {});
  ~PoseGraph();
  PoseGraph(const PoseGraph&) = delete;
  PoseGraph& operator=(const PoseGraph&) = delete;

  // Families as in FactorGraph: registering twice keeps the first options. in_local and in_global mean nothing
  // here: every family with a weight above 0 is in every solve.
  void register_family(const std::string& name, const FamilyOptions& options);
  bool has_family(const std::string& name) const;
  void set_family_weight(const std::string& name, double weight);
  void set_family_options(const std::string& name, const FamilyOptions& options);  // registers it if new
  FamilyOptions family_options(const std::string& name) const;

  // Nodes are keyed by the keyframe's id; adding an id twice throws.
  void add_node(KeyframeId id, Timestamp stamp, const Eigen::Isometry3d& T_world_body);
  bool has_node(KeyframeId id) const;
  std::optional<Eigen::Isometry3d> pose(KeyframeId id) const;
  std::size_t node_count() const;
  std::vector<PoseGraphNode> nodes() const;  // in id order
  void set_pose(KeyframeId id, const Eigen::Isometry3d& T_world_body);
  // A fixed node's rotation and position stay constant in every solve (the gauge: the first node, or the
  // window's newest ones, whose estimate the window owns). Nothing is fixed by default.
  void set_fixed(KeyframeId id, bool fixed);

  // Plugin-owned variables a factor may touch besides node poses (a GPS alignment). The manifold may be null.
  VariableId add_variable(const std::string& label, std::vector<double> initial,
                          std::shared_ptr<ceres::Manifold> manifold = nullptr);
  std::optional<std::vector<double>> variable_value(VariableId id) const;
  void set_variable_value(VariableId id, std::vector<double> value);
  void set_variable_fixed(VariableId id, bool fixed);

  // A RelativePoseFactor between two nodes. `information` is Λ of the error [position in a's frame; rotation],
  // and must be symmetric positive semi-definite (relative_pose_information() in lvio/relative_pose_factor.hpp
  // makes one from the window's covariance).
  FactorId add_relative(const std::string& family, KeyframeId a, KeyframeId b, const Eigen::Isometry3d& T_a_b,
                        const Matrix6d& information);
  // Any factor: its blocks are `refs` in order, each a node's Rotation (quaternion x, y, z, w) or Position, or
  // a variable of this graph; their sizes must match the cost function's.
  FactorId add_factor(const std::string& family, std::shared_ptr<ceres::CostFunction> cost,
                      const std::vector<VariableRef>& refs);
  bool remove_factor(FactorId id);  // false if there was no such factor
  std::size_t factor_count() const;
  std::size_t factor_count(const std::string& family) const;

  // What plugins change the pose graph with (PluginContext::submit_to_pose_graph): variables, their values and
  // fixed flags, factors and removals, with ids reserved from this graph. apply() checks it whole and applies all
  // of it or, throwing std::invalid_argument, nothing; it refuses keyframes, keyframe states and answers (the
  // nodes are the window's keyframes), fixed flags on nodes, and transactions made by another graph.
  Transaction transaction() const;
  void apply(const Transaction& tx);

  // Solves every node and variable the factors touch, on copies outside the lock (so factors and nodes keep
  // arriving meanwhile); one solve at a time. An unusable solution writes nothing back.
  Result solve();

  const PoseGraphSettings& settings() const { return settings_; }

  struct Impl;  // core/src/pose_graph_impl.hpp

 private:
  PoseGraphSettings settings_;
  std::unique_ptr<Impl> impl_;
};

// add_relative() into a pose-graph transaction, checked the same way before it is added.
FactorId add_relative(Transaction& tx, const std::string& family, KeyframeId a, KeyframeId b,
                      const Eigen::Isometry3d& T_a_b, const Matrix6d& information);

}  // namespace lvio
