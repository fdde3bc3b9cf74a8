// A window that follows a global correction (WindowMotion::Follow moves it rigidly, T ↦ C·T) takes the world
// directions along (WorldFrame::Direction: the IMU's gravity), in its states and in the marginal prior that holds
// them, so that the factors between them and the window see nothing. The graph is a chain of tilted keyframes, each
// with an accelerometer at rest (r = R_kᵀ·g − f_k) tying its attitude to one gravity direction, and relative poses
// between neighbours; the window is 3 keyframes, older ones marginalized.
#include <ceres/autodiff_cost_function.h>
#include <ceres/sphere_manifold.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "lvio/factor_graph.hpp"
#include "lvio/relative_pose_factor.hpp"

namespace {
using namespace lvio;

struct AtRest {
  Eigen::Vector3d f;  // the specific force measured, in the body frame, per unit gravity
  double sigma;
  template <class T>
  bool operator()(const T* q_, const T* g_, T* r) const {
    Eigen::Map<const Eigen::Quaternion<T>> q(q_);
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> g(g_);
    const Eigen::Matrix<T, 3, 1> e = q.conjugate() * g - f.cast<T>();
    for (int k = 0; k < 3; ++k) r[k] = e[k] / T(sigma);
    return true;
  }
};

Eigen::Isometry3d truth(int i) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.05 * std::sin(1.3 * i), Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(0.04 * std::cos(0.7 * i), Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(2.0 * i, 0.3 * i * i, 0.1 * i);
  return T;
}

struct Followed {
  Eigen::Vector3d gravity_before, gravity_after;
  std::map<KeyframeId, Eigen::Isometry3d> before, after;
  double prior_cost_before = 0, prior_cost_after = 0, at_rest_cost_before = 0, at_rest_cost_after = 0;
};

// Builds and solves the chain, moves it by C with the window following, and solves again.
Followed follow(const Eigen::Isometry3d& C, WorldFrame frame) {
  SolverSettings s;
  s.window_size = 3;
  s.old_keyframes = OldKeyframes::Marginalize;
  s.function_tolerance = 1e-14;
  s.max_iterations = 50;
  FactorGraph g(s);
  g.register_family("at_rest", {});
  g.register_family("relative", {});
  const Eigen::Vector3d down(0, 0, -1);
  Transaction first = g.transaction();
  const VariableId gravity =
      first.add_variable("gravity_direction", {0.02, -0.01, -1.0}, std::make_shared<ceres::SphereManifold<3>>(), frame);
  g.apply(first);
  std::vector<KeyframeId> ids;
  for (int i = 0; i < 8; ++i) {
    KeyframeState st;
    st.set_pose(truth(i));
    const KeyframeId k = g.add_keyframe(st);
    const auto q = VariableRef::keyframe(k, StateBlock::Rotation);
    g.add_factor("at_rest",
                 std::make_shared<ceres::AutoDiffCostFunction<AtRest, 3, 4, 3>>(
                     new AtRest{truth(i).linear().transpose() * down +
                                    0.01 * Eigen::Vector3d(std::sin(i), std::cos(2 * i), std::sin(3 * i)),
                                0.01}),
                 {q, VariableRef::variable(gravity)});
    if (!ids.empty())
      g.add_factor(
          "relative", std::make_shared<RelativePoseFactor>(truth(i - 1).inverse() * truth(i), 0.05, 0.01),
          {VariableRef::keyframe(ids.back(), StateBlock::Rotation),
           VariableRef::keyframe(ids.back(), StateBlock::Position), q, VariableRef::keyframe(k, StateBlock::Position)});
    ids.push_back(k);
    g.solve_local();
  }
  Followed run;
  const SolveReport solved = g.solve_local();
  run.prior_cost_before = solved.families.at("marginal_prior").mean_cost;
  run.at_rest_cost_before = solved.families.at("at_rest").mean_cost;
  run.gravity_before = Eigen::Vector3d(g.variable_value(gravity)->data());
  for (KeyframeId k : ids) run.before[k] = g.keyframe(k)->pose();
  // The keyframes behind the window take C; the window follows (what a Follow correction applies).
  std::map<KeyframeId, Eigen::Isometry3d> corrected;
  for (KeyframeId k : ids)
    if (k < solved.free_keyframes.front()) corrected[k] = C * run.before[k];
  g.correct_keyframes(corrected, C);
  const SolveReport after = g.solve_local();
  run.prior_cost_after = after.families.at("marginal_prior").mean_cost;
  run.at_rest_cost_after = after.families.at("at_rest").mean_cost;
  run.gravity_after = Eigen::Vector3d(g.variable_value(gravity)->data());
  for (KeyframeId k : ids) run.after[k] = g.keyframe(k)->pose();
  return run;
}

Eigen::Isometry3d tilted_correction() {
  Eigen::Isometry3d C = Eigen::Isometry3d::Identity();
  C.linear() = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  C.translation() = Eigen::Vector3d(3, -2, 0.5);
  return C;
}

TEST(WorldDirections, TurnWithAWindowThatFollowsACorrectionAndTheSolveFindsNothingToChange) {
  const Eigen::Isometry3d C = tilted_correction();
  const Followed run = follow(C, WorldFrame::Direction);
  EXPECT_NEAR((run.gravity_after - C.linear() * run.gravity_before).norm(), 0.0, 1e-9);
  double worst = 0;
  for (const auto& [k, T] : run.before) {
    const Eigen::Isometry3d moved = C * T;
    worst = std::max(worst, (run.after.at(k).translation() - moved.translation()).norm());
    worst = std::max(worst, Eigen::AngleAxisd(run.after.at(k).linear().transpose() * moved.linear()).angle());
  }
  std::printf("[figures] after a tilted Follow: worst keyframe change %.2e, prior cost %.6g -> %.6g\n", worst,
              run.prior_cost_before, run.prior_cost_after);
  EXPECT_LT(worst, 1e-6);
  EXPECT_NEAR(run.prior_cost_after, run.prior_cost_before, 1e-9 + 1e-6 * run.prior_cost_before);
  EXPECT_NEAR(run.at_rest_cost_after, run.at_rest_cost_before, 1e-9 + 1e-6 * run.at_rest_cost_before);
}

TEST(WorldDirections, AVariableThatIsNotOneStaysBehindAndTheFactorsFeelTheTilt) {
  // The control: the same chain with gravity declared an ordinary variable. The correction leaves it where it was,
  // and its prior with it, while the window turns: the solve can only split the 0.1 rad between them.
  const Eigen::Isometry3d C = tilted_correction();
  const Followed run = follow(C, WorldFrame::None);
  double worst = 0;
  for (const auto& [k, T] : run.before)
    worst = std::max(worst, Eigen::AngleAxisd(run.after.at(k).linear().transpose() * (C * T).linear()).angle());
  const double turned =
      std::acos(std::clamp(run.gravity_after.normalized().dot(run.gravity_before.normalized()), -1.0, 1.0));
  std::printf("[figures] control: window turned back by %.4f rad, gravity by %.4f rad, costs prior %.3g at rest %.3g\n",
              worst, turned, run.prior_cost_after, run.at_rest_cost_after);
  EXPECT_GT(run.prior_cost_after + run.at_rest_cost_after, 1.0) << "the control must show what the turn prevents";
}

TEST(WorldDirections, ADirectionNeedsThreeValues) {
  FactorGraph g;
  Transaction tx = g.transaction();
  tx.add_variable("bad", {1.0, 0.0}, nullptr, WorldFrame::Direction);
  EXPECT_THROW(g.apply(tx), std::invalid_argument);
}

}  // namespace
