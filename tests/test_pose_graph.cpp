// The keyframe pose graph on trajectories the tests make up: loops against drift, robust loops against wrong
// ones, gauge and family weights, plugin factors and variables, bad input, concurrent use.
#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "lvio/pose_graph.hpp"
#include "pose_test_helpers.hpp"

namespace {
using namespace lvio;
using test::diagonal_information;
using test::make_pose;

// 200 keyframes, 1.1 laps of a circle of radius 30 m with some height and roll, so the last 18 revisit the start.
constexpr int kNodes = 200;
constexpr int kLap = 182;                                            // keyframes per lap, rounded
constexpr double kSigmaT = 0.02, kSigmaR = 0.002, kYawBias = 0.004;  // odometry noise (m, rad) and drift (rad/step)

struct Loop {
  std::vector<Eigen::Isometry3d> truth, dead_reckoned;
  std::vector<Eigen::Isometry3d> odometry;  // measured T_i_i+1
};

Loop make_loop(unsigned seed = 1) {
  Loop s;
  for (int i = 0; i < kNodes; ++i) {
    const double a = 2 * M_PI * 1.1 * i / kNodes;
    s.truth.push_back(make_pose(Eigen::Vector3d(0.05 * std::sin(5 * a), 0, a + M_PI / 2),
                                {30 * std::cos(a), 30 * std::sin(a), 2 * std::sin(3 * a)}));
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> n;
  auto noise = [&](double s) -> Eigen::Vector3d { return Eigen::Vector3d(n(rng), n(rng), n(rng)) * s; };
  s.dead_reckoned.push_back(s.truth[0]);
  for (int i = 0; i + 1 < kNodes; ++i) {
    const Eigen::Isometry3d rel = s.truth[i].inverse() * s.truth[i + 1];
    s.odometry.push_back(rel * make_pose(noise(kSigmaR) + Eigen::Vector3d(0, 0, kYawBias), noise(kSigmaT)));
    s.dead_reckoned.push_back(s.dead_reckoned.back() * s.odometry.back());
  }
  return s;
}

// A graph of the loop's odometry, its first node fixed at the truth; the loop family registered as given.
void build(PoseGraph& g, const Loop& s, const FamilyOptions& loop_family = {}) {
  g.register_family("odometry", {});
  g.register_family("loop", loop_family);
  for (int i = 0; i < kNodes; ++i) g.add_node(i, Timestamp{i} * 100'000'000, s.dead_reckoned[i]);
  for (int i = 0; i + 1 < kNodes; ++i)
    g.add_relative("odometry", i, i + 1, s.odometry[i], diagonal_information(kSigmaT, kSigmaR));
  g.set_fixed(0, true);
}
void add_true_loops(PoseGraph& g, const Loop& s) {
  for (int a = 0; a + kLap < kNodes; a += 4)
    g.add_relative("loop", a, a + kLap, s.truth[a].inverse() * s.truth[a + kLap], diagonal_information(0.05, 0.005));
}
double end_error(const PoseGraph& g, const Loop& s) {
  return (g.pose(kNodes - 1)->translation() - s.truth.back().translation()).norm();
}
double ate(const PoseGraph& g, const Loop& s) {
  double sum = 0;
  for (int i = 0; i < kNodes; ++i) sum += (g.pose(i)->translation() - s.truth[i].translation()).squaredNorm();
  return std::sqrt(sum / kNodes);
}

TEST(PoseGraph, LoopsUndoTheDrift) {
  const Loop s = make_loop();
  PoseGraph with, without;
  build(with, s);
  build(without, s);
  add_true_loops(with, s);
  const double drifted = end_error(with, s), drifted_ate = ate(with, s);
  ASSERT_GT(drifted, 15.0);  // the yaw bias alone turns the circle by 0.8 rad

  const auto r = with.solve();
  EXPECT_TRUE(r.ran && r.converged) << r.message;
  EXPECT_EQ(r.corrected.size(), static_cast<std::size_t>(kNodes - 1));  // all but the fixed first node
  EXPECT_EQ(r.families.at("loop").count, 5);
  EXPECT_LT(end_error(with, s), drifted / 10) << "from " << drifted;
  // What is left is the odometry's random walk between the loops: 0.002 rad/step over ~80 steps, 30 m arms.
  EXPECT_LT(ate(with, s), 1.0);
  EXPECT_LT(ate(with, s), drifted_ate / 10) << "from " << drifted_ate;

  without.solve();
  EXPECT_GT(end_error(without, s), 0.9 * drifted);
  EXPECT_GT(ate(without, s), 5.0);
}

TEST(PoseGraph, CauchyLossKeepsAWrongLoopFromBendingTheGraph) {
  const Loop s = make_loop(2);
  FamilyOptions cauchy;
  cauchy.loss = RobustLoss::Cauchy;
  // In whitened units. The true loops' first residuals are ~400 (20 m of drift over 0.05 m); a kernel much
  // tighter than 10 would reject them too (3 does, from this drift), since bending the whole chain costs more.
  cauchy.loss_scale = 10;
  double damage[2], ate_wrong[2];
  for (int robust = 0; robust < 2; ++robust) {
    double ate_of[2];
    for (int wrong = 0; wrong < 2; ++wrong) {
      PoseGraph g;
      build(g, s, robust ? cauchy : FamilyOptions{});
      add_true_loops(g, s);
      // Keyframe 40 claimed to be where 120 is: 60 m apart on the circle.
      if (wrong) g.add_relative("loop", 40, 120, Eigen::Isometry3d::Identity(), diagonal_information(0.05, 0.005));
      g.solve();
      ate_of[wrong] = ate(g, s);
    }
    EXPECT_LT(ate_of[0], 1.5) << "true loops only, robust " << robust;
    damage[robust] = ate_of[1] - ate_of[0];
    ate_wrong[robust] = ate_of[1];
  }
  EXPECT_GT(damage[0], 10.0);
  EXPECT_LT(std::abs(damage[1]), 0.3);
  EXPECT_LT(ate_wrong[1], ate_wrong[0] / 10);
}

TEST(PoseGraph, FixedNodesStayAndWeightZeroRemovesAFamily) {
  const Loop s = make_loop(3);
  PoseGraph g;
  build(g, s);
  add_true_loops(g, s);
  g.set_fixed(kNodes - 1, true);  // as the window's newest keyframe would be
  g.set_family_weight("loop", 0.0);
  auto r = g.solve();
  EXPECT_TRUE(r.ran);
  EXPECT_EQ(r.families.count("loop"), 0u);
  for (int i = 0; i < kNodes; ++i)  // odometry alone: the dead-reckoned chain is its optimum
    EXPECT_LT((g.pose(i)->matrix() - s.dead_reckoned[i].matrix()).norm(), 1e-6) << i;

  g.set_family_weight("loop", 1.0);
  r = g.solve();
  EXPECT_EQ(r.corrected.count(0), 0u);
  EXPECT_EQ(r.corrected.count(kNodes - 1), 0u);
  EXPECT_TRUE(g.pose(0)->isApprox(s.dead_reckoned[0], 1e-15));
  EXPECT_TRUE(g.pose(kNodes - 1)->isApprox(s.dead_reckoned.back(), 1e-15));
  EXPECT_GT((g.pose(kNodes / 2)->translation() - s.dead_reckoned[kNodes / 2].translation()).norm(), 1.0);
}

// A GPS-like factor, r = (p + t − z)/σ, on a node's position and a plugin variable t (a frame offset).
struct OffsetPosition {
  Eigen::Vector3d z;
  template <class T>
  bool operator()(const T* p, const T* t, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (p[k] + t[k] - T(z[k])) / T(0.1);
    return true;
  }
};

TEST(PoseGraph, PluginFactorsAndVariables) {
  const Loop s = make_loop(4);
  PoseGraph g;
  build(g, s);
  g.register_family("gps", {});
  const Eigen::Vector3d offset(100, -50, 3);
  const VariableId t = g.add_variable("gps offset", {0, 0, 0});
  for (int i = 0; i < kNodes; i += 10) {
    auto cost = std::make_shared<ceres::AutoDiffCostFunction<OffsetPosition, 3, 3, 3>>(
        new OffsetPosition{s.truth[i].translation() + offset});
    g.add_factor("gps", cost, {VariableRef::keyframe(i, StateBlock::Position), VariableRef::variable(t)});
  }
  EXPECT_EQ(g.factor_count("gps"), 20u);
  g.solve();
  const auto value = g.variable_value(t);
  ASSERT_TRUE(value);
  EXPECT_LT((Eigen::Vector3d((*value)[0], (*value)[1], (*value)[2]) - offset).norm(), 0.2);
  EXPECT_LT(ate(g, s), 1.0);
}

TEST(PoseGraph, BadInputIsRejectedWithAClearMessage) {
  PoseGraph g;
  g.register_family("odometry", {});
  g.add_node(1, 0, Eigen::Isometry3d::Identity());
  g.add_node(2, 1, make_pose({0, 0, 0.1}, {1, 0, 0}));
  const Matrix6d info = diagonal_information(0.1, 0.01);
  auto message_of = [](auto&& call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  EXPECT_NE(message_of([&] { g.add_relative("odometry", 1, 7, I, info); }).find("unknown node 7"), std::string::npos);
  EXPECT_NE(message_of([&] { g.add_relative("lopo", 1, 2, I, info); }).find("'lopo' was never registered"),
            std::string::npos);
  EXPECT_NE(message_of([&] { g.add_node(2, 0, I); }).find("node 2 already exists"), std::string::npos);
  EXPECT_THROW(g.set_pose(9, I), std::invalid_argument);
  EXPECT_THROW(g.set_fixed(9, true), std::invalid_argument);
  EXPECT_THROW(g.set_family_weight("odometry", -1), std::invalid_argument);
  FamilyOptions huber;
  huber.loss = RobustLoss::Huber;
  huber.loss_scale = 0;
  EXPECT_NE(message_of([&] { g.set_family_options("odometry", huber); }).find("loss_scale must be > 0"),
            std::string::npos);
  huber.loss_scale = 2;
  g.set_family_options("odometry", huber);
  EXPECT_EQ(g.family_options("odometry").loss, RobustLoss::Huber);
  EXPECT_THROW(g.family_options("lopo"), std::invalid_argument);
  EXPECT_THROW(g.add_relative("odometry", 1, 1, I, info), std::invalid_argument);
  Matrix6d asymmetric = info;
  asymmetric(0, 3) = 1.0;
  EXPECT_NE(message_of([&] { g.add_relative("odometry", 1, 2, I, asymmetric); }).find("not symmetric"),
            std::string::npos);
  Matrix6d indefinite = info;
  indefinite(5, 5) = -1.0;
  EXPECT_NE(message_of([&] { g.add_relative("odometry", 1, 2, I, indefinite); }).find("positive semi-definite"),
            std::string::npos);
  auto position_cost = std::make_shared<ceres::AutoDiffCostFunction<OffsetPosition, 3, 3, 3>>(
      new OffsetPosition{Eigen::Vector3d::Zero()});
  EXPECT_NE(message_of([&] {
              g.add_factor(
                  "odometry", position_cost,
                  {VariableRef::keyframe(1, StateBlock::Rotation), VariableRef::keyframe(2, StateBlock::Position)});
            }).find("has size 4, the cost expects 3"),
            std::string::npos);
  EXPECT_THROW(
      g.add_factor("odometry", position_cost,
                   {VariableRef::keyframe(1, StateBlock::Velocity), VariableRef::keyframe(2, StateBlock::Position)}),
      std::invalid_argument);
  EXPECT_THROW(g.add_factor("odometry", position_cost,
                            {VariableRef::keyframe(1, StateBlock::Position), VariableRef::variable(5)}),
               std::invalid_argument);
  EXPECT_EQ(g.factor_count(), 0u);
  EXPECT_FALSE(g.solve().ran);
  const FactorId id = g.add_relative("odometry", 1, 2, I, info);
  EXPECT_TRUE(g.remove_factor(id));
  EXPECT_FALSE(g.remove_factor(id));
}

TEST(PoseGraph, FactorsAndNodesArriveWhileItSolves) {
  const Loop s = make_loop(5);
  PoseGraph g;
  build(g, s);
  add_true_loops(g, s);
  std::thread solver([&] {
    for (int k = 0; k < 3; ++k) g.solve();
  });
  for (int i = kNodes; i < kNodes + 50; ++i) {  // the trajectory goes on meanwhile
    g.add_node(i, i, s.dead_reckoned.back());
    g.add_relative("odometry", i - 1, i, Eigen::Isometry3d::Identity(), diagonal_information(kSigmaT, kSigmaR));
    g.set_pose(i - 1, *g.pose(i - 1));
  }
  solver.join();
  EXPECT_EQ(g.node_count(), static_cast<std::size_t>(kNodes + 50));
  g.solve();
  PoseGraph reference;  // the same loop solved alone: the nodes hanging off its end change nothing
  build(reference, s);
  add_true_loops(reference, s);
  reference.solve();
  for (int i = 0; i < kNodes; ++i)
    EXPECT_LT((g.pose(i)->translation() - reference.pose(i)->translation()).norm(), 0.01) << i;
}

}  // namespace
