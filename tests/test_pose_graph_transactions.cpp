// Plugins change the keyframe pose graph with transactions: applied whole or not at all, ids reserved from the
// pose graph, no keyframes, and each graph refuses the other's.
#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include "lvio/factor_graph.hpp"
#include "lvio/pose_graph.hpp"
#include "pose_test_helpers.hpp"

namespace {
using namespace lvio;
using test::diagonal_information;
using test::make_pose;

// A position fix of a node through a plugin variable (an offset): r = (p + t − z) / 0.1 m.
struct OffsetFix {
  Eigen::Vector3d z;
  template <class T>
  bool operator()(const T* p, const T* t, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (p[k] + t[k] - T(z[k])) / T(0.1);
    return true;
  }
};
std::shared_ptr<ceres::CostFunction> offset_fix(const Eigen::Vector3d& z) {
  return std::make_shared<ceres::AutoDiffCostFunction<OffsetFix, 3, 3, 3>>(new OffsetFix{z});
}

// Four nodes one metre apart on x, tied by odometry; the first fixed.
void build(PoseGraph& g) {
  g.register_family("odometry", {});
  g.register_family("gps", {});
  for (KeyframeId i = 1; i <= 4; ++i) g.add_node(i, Timestamp(i), make_pose({0, 0, 0}, {double(i), 0, 0}));
  for (KeyframeId i = 1; i < 4; ++i)
    g.add_relative("odometry", i, i + 1, make_pose({0, 0, 0}, {1, 0, 0}), diagonal_information(0.01, 0.001));
  g.set_fixed(1, true);
}

std::string message_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

TEST(PoseGraphTransaction, AVariableAndTheFactorsNamingItArriveTogetherAndSolve) {
  PoseGraph g;
  build(g);
  const Eigen::Vector3d offset(10, -5, 2);
  Transaction tx = g.transaction();
  const VariableId t = tx.add_variable("gps offset", {0, 0, 0});
  for (KeyframeId i = 1; i <= 4; ++i)
    tx.add_factor("gps", offset_fix(Eigen::Vector3d(double(i), 0, 0) + offset),
                  {VariableRef::keyframe(i, StateBlock::Position), VariableRef::variable(t)});
  EXPECT_EQ(g.factor_count("gps"), 0u);  // nothing before it is applied
  g.apply(tx);
  EXPECT_EQ(g.factor_count("gps"), 4u);
  ASSERT_TRUE(g.solve().ran);
  const auto value = g.variable_value(t);
  ASSERT_TRUE(value);
  EXPECT_LT((Eigen::Vector3d((*value)[0], (*value)[1], (*value)[2]) - offset).norm(), 1e-6);
}

TEST(PoseGraphTransaction, AFailingTransactionChangesNothing) {
  PoseGraph g;
  build(g);
  const std::size_t factors = g.factor_count();
  Transaction tx = g.transaction();
  const VariableId t = tx.add_variable("gps offset", {0, 0, 0});
  tx.add_factor("gps", offset_fix(Eigen::Vector3d::Zero()),
                {VariableRef::keyframe(2, StateBlock::Position), VariableRef::variable(t)});
  add_relative(tx, "odometry", 1, 3, make_pose({0, 0, 0}, {2, 0, 0}), diagonal_information(0.01, 0.001));
  tx.add_factor("gps", offset_fix(Eigen::Vector3d::Zero()),  // its second block is a rotation: size 4, not 3
                {VariableRef::keyframe(2, StateBlock::Position), VariableRef::keyframe(3, StateBlock::Rotation)});
  EXPECT_NE(message_of([&] { g.apply(tx); }).find("has size 4, the cost expects 3"), std::string::npos);
  EXPECT_EQ(g.factor_count(), factors);
  EXPECT_FALSE(g.variable_value(t));
}

TEST(PoseGraphTransaction, ValuesFixedFlagsAndRemovals) {
  PoseGraph g;
  build(g);
  Transaction add = g.transaction();
  const VariableId t = add.add_variable("gps offset", {0, 0, 0});
  add.set_constant(VariableRef::variable(t), true);
  const FactorId fix = add.add_factor("gps", offset_fix({3, 1, 0}),
                                      {VariableRef::keyframe(3, StateBlock::Position), VariableRef::variable(t)});
  g.apply(add);
  Transaction set = g.transaction();
  set.set_variable_value(t, {0, 1, 0});
  g.apply(set);
  g.solve();
  EXPECT_EQ(*g.variable_value(t), (std::vector<double>{0, 1, 0}));  // fixed: the solve left it
  Transaction remove = g.transaction();
  remove.remove_variable(t);  // with the factor naming it
  g.apply(remove);
  EXPECT_FALSE(g.variable_value(t));
  EXPECT_EQ(g.factor_count("gps"), 0u);
  Transaction again = g.transaction();
  again.remove_factor(fix);  // already gone with its variable: not an error
  again.remove_variable(t);
  EXPECT_NO_THROW(g.apply(again));
}

TEST(PoseGraphTransaction, KeyframesNodeFlagsAndTheOtherGraphsTransactionsAreRefused) {
  PoseGraph g;
  build(g);
  FactorGraph window;
  Transaction keyframe = g.transaction();
  keyframe.add_keyframe(KeyframeState{});
  EXPECT_NE(message_of([&] { g.apply(keyframe); }).find("nodes are the window's keyframes"), std::string::npos);
  Transaction node_flag = g.transaction();
  node_flag.set_constant(VariableRef::keyframe(2, StateBlock::Position), true);
  EXPECT_NE(message_of([&] { g.apply(node_flag); }).find("set_constant on node 2"), std::string::npos);
  Transaction unknown = g.transaction();
  unknown.set_variable_value(42, {1});
  EXPECT_NE(message_of([&] { g.apply(unknown); }).find("unknown variable 42"), std::string::npos);
  const Transaction of_the_window = window.transaction();
  EXPECT_NE(message_of([&] { g.apply(of_the_window); }).find("made for another graph"), std::string::npos);
  const Transaction of_the_pose_graph = g.transaction();
  EXPECT_NE(message_of([&] { window.apply(of_the_pose_graph); }).find("made for another graph"), std::string::npos);
}

// Ids come from the pose graph, shared by its direct calls and its transactions: none is handed out twice.
TEST(PoseGraphTransaction, IdsAreTheGraphs) {
  PoseGraph g;
  build(g);
  Transaction tx = g.transaction();
  const VariableId a = tx.add_variable("a", {0, 0, 0});
  const VariableId b = g.add_variable("b", {0, 0, 0});
  EXPECT_NE(a, b);
  const FactorId f = add_relative(tx, "odometry", 2, 4, make_pose({0, 0, 0}, {2, 0, 0}), diagonal_information(0.01, 0.001));
  const FactorId d = g.add_relative("odometry", 1, 4, make_pose({0, 0, 0}, {3, 0, 0}), diagonal_information(0.01, 0.001));
  EXPECT_NE(f, d);
  g.apply(tx);
  EXPECT_TRUE(g.remove_factor(f));
  EXPECT_TRUE(g.remove_factor(d));
}

}  // namespace
