#pragma once
// The pose graph's internals, shared by its methods (pose_graph.cpp) and its transactions (pose_graph_apply.cpp).
// Everything here is guarded by `mutex`; `solve_mutex` lets one solve run at a time.
#include <ceres/cost_function.h>
#include <ceres/manifold.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "lvio/pose_graph.hpp"

namespace lvio {

struct PoseGraph::Impl {
  // One parameter block: a node's rotation (x, y, z, w) or position, or a plugin variable.
  struct Block {
    std::vector<double> values;
    std::shared_ptr<ceres::Manifold> manifold;
    bool fixed = false;
    std::uint64_t revision = 0;  // bumped when a value is set: a solve never overwrites a newer value
  };
  struct Factor {
    std::string family;
    std::shared_ptr<ceres::CostFunction> cost;
    std::vector<VariableRef> refs;
  };

  mutable std::mutex mutex;
  std::mutex solve_mutex;
  std::map<KeyframeId, Timestamp> nodes;
  std::map<VariableId, std::string> labels;
  std::map<VariableRef, Block> blocks;
  std::map<FactorId, Factor> factors;
  std::map<std::string, FamilyOptions> families;
  std::shared_ptr<GraphIds> ids = std::make_shared<GraphIds>();  // variables and factors; nodes are keyframes
  std::shared_ptr<ceres::Manifold> quaternion = std::make_shared<ceres::EigenQuaternionManifold>();

  static std::string node_name(KeyframeId id) { return "node " + std::to_string(id); }
  static VariableRef rotation_of(KeyframeId id) { return VariableRef::keyframe(id, StateBlock::Rotation); }
  static VariableRef position_of(KeyframeId id) { return VariableRef::keyframe(id, StateBlock::Position); }

  void store(KeyframeId id, const Eigen::Isometry3d& T);
  Eigen::Isometry3d load(KeyframeId id) const;
  void require_node(KeyframeId id, const std::string& caller) const;
  Block& variable(VariableId id, const std::string& caller);
  FamilyOptions& family(const std::string& name, const std::string& caller);
  const FamilyOptions& family(const std::string& name, const std::string& caller) const;

  // Throws std::invalid_argument, starting with `what`, unless the variable can be added.
  static void check_variable(const std::string& what, const std::string& label, const std::vector<double>& values,
                             const ceres::Manifold* manifold);
  // Throws std::invalid_argument, starting with `what`, unless the factor can be added: its family registered,
  // its blocks node rotations, node positions or variables whose sizes (size_of: the size, or nothing for a
  // block that does not exist) match the cost's.
  void check_factor(const std::string& what, const std::string& family, const ceres::CostFunction* cost,
                    const std::vector<VariableRef>& refs,
                    const std::function<std::optional<int>(const VariableRef&)>& size_of) const;
  // A block's size now, or nothing.
  std::optional<int> size_of(const VariableRef& r) const;
  void remove_variable(VariableId id);  // with every factor touching it; nothing if it is gone
};

}  // namespace lvio
