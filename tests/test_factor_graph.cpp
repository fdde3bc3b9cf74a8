#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "lvio/factor_graph.hpp"
#include "lvio/relative_pose_factor.hpp"

namespace {
using namespace lvio;

// r = (x - target) / sigma on a block of any size.
struct Prior {
  std::vector<double> target;
  double sigma;
  template <class T>
  bool operator()(const T* x, T* r) const {
    for (std::size_t k = 0; k < target.size(); ++k) r[k] = (x[k] - T(target[k])) / T(sigma);
    return true;
  }
};

std::shared_ptr<ceres::CostFunction> prior1(double target, double sigma = 1.0) {
  return std::make_shared<ceres::AutoDiffCostFunction<Prior, 1, 1>>(new Prior{{target}, sigma});
}
std::shared_ptr<ceres::CostFunction> prior3(const Eigen::Vector3d& t, double sigma = 1.0) {
  return std::make_shared<ceres::AutoDiffCostFunction<Prior, 3, 3>>(new Prior{{t.x(), t.y(), t.z()}, sigma});
}

// Rotation prior on a quaternion block: r = 2·vec(q_target⁻¹ q).
struct RotationPrior {
  Eigen::Quaterniond target;
  template <class T>
  bool operator()(const T* q_, T* r) const {
    Eigen::Map<const Eigen::Quaternion<T>> q(q_);
    const Eigen::Quaternion<T> d = target.cast<T>().conjugate() * q;
    for (int k = 0; k < 3; ++k) r[k] = T(2) * d.vec()[k];
    return true;
  }
};

TEST(FactorGraph, FamilyWeightsChangeTheSolve) {
  FactorGraph g;
  g.register_family("a", {});
  g.register_family("b", {});
  const auto x = g.add_variable("x", {0.3});
  g.add_factor("a", prior1(0.0), {VariableRef::variable(x)});
  g.add_factor("b", prior1(1.0), {VariableRef::variable(x)});

  ASSERT_TRUE(g.solve_local().ran);  // no keyframes: variable-only factors still solve
  // Tolerances here are the solver's convergence tolerance, not the model's.
  EXPECT_NEAR(g.variable_value(x)->at(0), 0.5, 1e-4);

  g.set_family_weight("b", 3.0);  // weighted mean (1·0 + 3·1) / 4
  g.solve_local();
  EXPECT_NEAR(g.variable_value(x)->at(0), 0.75, 1e-4);

  g.set_family_weight("b", 0.0);  // weight 0 takes the family out
  const auto report = g.solve_local();
  EXPECT_NEAR(g.variable_value(x)->at(0), 0.0, 1e-4);
  EXPECT_EQ(report.families.count("b"), 0u);
}

TEST(FactorGraph, RobustLossLimitsAnOutlier) {
  auto solve_with = [](RobustLoss loss) {
    FactorGraph g;
    FamilyOptions o;
    o.loss = loss;
    o.loss_scale = 1.0;
    g.register_family("fix", o);
    const auto x = g.add_variable("x", {0.0});
    for (int i = 0; i < 5; ++i) g.add_factor("fix", prior1(0.0), {VariableRef::variable(x)});
    g.add_factor("fix", prior1(100.0), {VariableRef::variable(x)});  // one gross outlier
    g.solve_local();
    return g.variable_value(x)->at(0);
  };
  EXPECT_NEAR(solve_with(RobustLoss::None), 100.0 / 6.0, 1e-2);
  EXPECT_LT(std::abs(solve_with(RobustLoss::Huber)), 0.5);
}

TEST(FactorGraph, ResidualStatisticsPerFamily) {
  FactorGraph g;
  g.register_family("a", {});
  FamilyOptions heavy;
  heavy.weight = 4.0;
  g.register_family("b", heavy);
  const auto x = g.add_variable("x", {0.0});
  g.add_factor("a", prior1(0.0), {VariableRef::variable(x)});
  g.add_factor("a", prior1(2.0), {VariableRef::variable(x)});
  g.add_factor("b", prior1(1.0), {VariableRef::variable(x)});
  const auto r = g.solve_local();
  // Minimum of ½x² + ½(x-2)² + 4·½(x-1)² is x = 1; unweighted costs: a = {0.5, 0.5}, b = {0}.
  ASSERT_EQ(r.families.at("a").count, 2);
  EXPECT_NEAR(r.families.at("a").mean_cost, 0.5, 1e-3);
  EXPECT_NEAR(r.families.at("a").max_cost, 0.5, 1e-3);
  EXPECT_NEAR(r.families.at("b").mean_cost, 0.0, 1e-3);
  EXPECT_NEAR(r.families.at("a").chi2_share + r.families.at("b").chi2_share, 1.0, 1e-12);
  EXPECT_NEAR(r.families.at("a").chi2_share, 1.0, 1e-3);
}

TEST(FactorGraph, SlidingWindowFreesOnlyTheNewestKeyframes) {
  SolverSettings s;
  s.window_size = 10;
  s.anchor_first_keyframe = false;
  FactorGraph g(s);
  g.register_family("gps", {});
  std::vector<KeyframeId> ids;
  for (int i = 0; i < 15; ++i) {
    KeyframeState k;
    k.stamp = i;
    ids.push_back(g.add_keyframe(k));
  }
  g.solve_local();  // nothing to solve yet, but all 15 have now been in a local solve
  for (int i = 0; i < 15; ++i)
    g.add_factor("gps", prior3(Eigen::Vector3d(i, 1, 0)), {VariableRef::keyframe(ids[i], StateBlock::Position)});
  const auto report = g.solve_local();
  EXPECT_EQ(report.free_keyframes, std::vector<KeyframeId>(ids.begin() + 5, ids.end()));
  for (int i = 0; i < 15; ++i) {
    const Eigen::Vector3d p = g.keyframe(ids[i])->position;
    if (i < 5) {
      EXPECT_EQ(p, Eigen::Vector3d::Zero()) << "keyframe " << i << " is outside the window and must stay fixed";
    } else {
      EXPECT_NEAR((p - Eigen::Vector3d(i, 1, 0)).norm(), 0.0, 1e-4);
    }
  }
}

TEST(FactorGraph, KeyframesNeverSolvedAreFreeEvenOutsideTheWindow) {
  SolverSettings s;
  s.window_size = 3;
  s.anchor_first_keyframe = false;
  FactorGraph g(s);
  g.register_family("gps", {});
  for (int i = 0; i < 8; ++i) {
    const auto id = g.add_keyframe({});
    g.add_factor("gps", prior3(Eigen::Vector3d(i, 0, 0)), {VariableRef::keyframe(id, StateBlock::Position)});
  }
  EXPECT_EQ(g.solve_local().free_keyframes.size(), 8u) << "coalesced keyframes must each be optimized once";
  g.add_keyframe({});
  EXPECT_EQ(g.solve_local().free_keyframes.size(), 3u);
}

TEST(FactorGraph, RotationsStayOnTheManifold) {
  SolverSettings s;
  s.anchor_first_keyframe = false;
  FactorGraph g(s);
  g.register_family("att", {});
  const auto id = g.add_keyframe({});
  const Eigen::Quaterniond target(Eigen::AngleAxisd(1.2, Eigen::Vector3d(1, 2, 3).normalized()));
  g.add_factor("att", std::make_shared<ceres::AutoDiffCostFunction<RotationPrior, 3, 4>>(new RotationPrior{target}),
               {VariableRef::keyframe(id, StateBlock::Rotation)});
  g.solve_local();
  const auto q = g.keyframe(id)->rotation;
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  EXPECT_NEAR(q.angularDistance(target), 0.0, 1e-4);
}

TEST(FactorGraph, AnchorHoldsTheFirstPose) {
  FactorGraph g;  // anchor_first_keyframe defaults to true
  g.register_family("gps", {});
  const auto a = g.add_keyframe({});
  g.add_factor("gps", prior3({5, 5, 5}), {VariableRef::keyframe(a, StateBlock::Position)});
  g.solve_local();
  EXPECT_EQ(g.keyframe(a)->position, Eigen::Vector3d::Zero());
}

TEST(FactorGraph, ConstantBlocksDoNotMove) {
  FactorGraph g;
  g.register_family("p", {});
  const auto x = g.add_variable("x", {0.0});
  g.add_factor("p", prior1(4.0), {VariableRef::variable(x)});
  g.set_constant(VariableRef::variable(x), true);
  g.solve_local();
  EXPECT_EQ(g.variable_value(x)->at(0), 0.0);
  g.set_constant(VariableRef::variable(x), false);
  g.solve_local();
  EXPECT_NEAR(g.variable_value(x)->at(0), 4.0, 1e-4);
}

TEST(FactorGraph, RemovingAVariableRemovesItsFactors) {
  FactorGraph g;
  g.register_family("p", {});
  const auto x = g.add_variable("x", {0.0});
  const auto y = g.add_variable("y", {0.0});
  const auto fx = g.add_factor("p", prior1(1.0), {VariableRef::variable(x)});
  g.add_factor("p", prior1(1.0), {VariableRef::variable(y)});
  EXPECT_EQ(g.factor_count("p"), 2u);
  g.remove_variable(y);
  EXPECT_EQ(g.factor_count("p"), 1u);
  g.remove_factor(fx);
  EXPECT_EQ(g.factor_count(), 0u);
  EXPECT_FALSE(g.variable_value(y).has_value());
}

TEST(FactorGraph, MisuseIsReportedClearly) {
  FactorGraph g;
  g.register_family("p", {});
  const auto x = g.add_variable("x", {0.0, 0.0});
  auto what = [](const std::function<void()>& fn) {
    try {
      fn();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(what([&] { g.add_factor("nope", prior1(0), {VariableRef::variable(x)}); }).find("never registered"),
            std::string::npos);
  EXPECT_NE(what([&] { g.add_factor("p", prior1(0), {VariableRef::variable(x)}); }).find("has size 2"),
            std::string::npos);
  EXPECT_NE(what([&] { g.add_factor("p", prior1(0), {VariableRef::variable(99)}); }).find("unknown block"),
            std::string::npos);
  EXPECT_NE(what([&] { g.set_family_weight("p", -1); }).find(">= 0"), std::string::npos);
}

}  // namespace

namespace {

// r = (p_j - p_i - d) / sigma: a relative position factor between two keyframes.
struct Step {
  Eigen::Vector3d d;
  double sigma;
  template <class T>
  bool operator()(const T* pi, const T* pj, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (pj[k] - pi[k] - T(d[k])) / T(sigma);
    return true;
  }
};

std::shared_ptr<ceres::CostFunction> step(const Eigen::Vector3d& d, double sigma = 1.0) {
  return std::make_shared<ceres::AutoDiffCostFunction<Step, 3, 3, 3>>(new Step{d, sigma});
}

VariableRef pos(KeyframeId k) { return VariableRef::keyframe(k, StateBlock::Position); }

TEST(FactorGraphWindow, FactorsBehindTheWindowAreFreed) {
  SolverSettings s;
  s.window_size = 5;
  FactorGraph g(s);
  g.register_family("local", {});
  KeyframeId prev = 0;
  for (int i = 0; i < 100; ++i) {
    const KeyframeId k = g.add_keyframe({});
    if (prev) g.add_factor("local", step({1, 0, 0}), {pos(prev), pos(k)});
    g.add_factor("local", prior3(Eigen::Vector3d(i, 0, 0), 10.0), {pos(k)});
    g.solve_local();
    prev = k;
  }
  // The window's 5 keyframes: 5 priors and the 5 steps that reach them.
  EXPECT_EQ(g.factor_count("local"), 10u);
  EXPECT_EQ(g.factor_count(), 10u);
  // A factor that arrives on keyframes no local solve frees again is not kept; removing it is harmless.
  const FactorId late = g.add_factor("local", step({1, 0, 0}), {pos(1), pos(2)});
  EXPECT_EQ(g.factor_count("local"), 10u);
  g.remove_factor(late);
  EXPECT_NEAR(g.keyframe(prev)->position.x(), 99.0, 1e-3);
}

TEST(FactorGraphWindow, TheSnapshotHoldsTheSolvedStatesAndEachFactorsCost) {
  SolverSettings s;
  s.window_size = 2;
  s.anchor_first_keyframe = false;
  s.function_tolerance = 1e-12;
  FactorGraph g(s);
  g.register_family("p", {});
  const KeyframeId a = g.add_keyframe({});
  const KeyframeId b = g.add_keyframe({});
  const VariableId x = g.add_variable("x", {0.0});
  const FactorId fa = g.add_factor("p", prior3({1, 0, 0}), {pos(a)});
  const FactorId fb = g.add_factor("p", prior3({0, 2, 0}), {pos(b)});
  const FactorId fx1 = g.add_factor("p", prior1(1.0), {VariableRef::variable(x)});
  const FactorId fx2 = g.add_factor("p", prior1(3.0), {VariableRef::variable(x)});
  const SolveReport r = g.solve_local();
  ASSERT_TRUE(r.snapshot);
  const GraphSnapshot& snap = *r.snapshot;
  ASSERT_TRUE(snap.keyframe(a) && snap.keyframe(b));
  EXPECT_EQ(snap.keyframe(b)->position, g.keyframe(b)->position);
  EXPECT_NEAR(snap.keyframe(b)->position.y(), 2.0, 1e-4);
  ASSERT_TRUE(snap.variable(x));
  EXPECT_NEAR(snap.variable(x)->at(0), 2.0, 1e-4);
  EXPECT_NEAR(*snap.cost(fa), 0.0, 1e-8);
  EXPECT_NEAR(*snap.cost(fb), 0.0, 1e-8);
  EXPECT_NEAR(*snap.cost(fx1), 0.5, 1e-4);  // ½·(2 - 1)²
  EXPECT_NEAR(*snap.cost(fx2), 0.5, 1e-4);
  // Later changes to the graph do not reach a snapshot already handed out.
  g.set_variable_value(x, {7.0});
  EXPECT_NEAR(snap.variable(x)->at(0), 2.0, 1e-4);
  EXPECT_FALSE(snap.cost(12345).has_value());
}

TEST(FactorGraphWindow, EachKeyframeThatLeavesTheWindowDepartsOnceWithItsRelativePoseAndInformation) {
  SolverSettings s;
  s.window_size = 3;
  s.function_tolerance = 1e-12;
  FactorGraph g(s);
  g.register_family("p", {});
  const double sigma_t = 0.1, sigma_r = 0.02;
  std::vector<WindowDeparture> departures;
  std::vector<KeyframeId> ids;
  Eigen::Isometry3d step_pose = Eigen::Isometry3d::Identity();
  step_pose.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  step_pose.translation() = Eigen::Vector3d(1, 0, 0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 12; ++i) {
    KeyframeState st;
    st.stamp = from_seconds(0.1 * i);
    st.set_pose(T);
    const KeyframeId k = g.add_keyframe(st);
    if (!ids.empty())
      g.add_factor("p", std::make_shared<RelativePoseFactor>(step_pose, sigma_t, sigma_r),
                   {VariableRef::keyframe(ids.back(), StateBlock::Rotation), pos(ids.back()),
                    VariableRef::keyframe(k, StateBlock::Rotation), pos(k)});
    // Absolute fixes the pose graph has its own of: they must not enter the departure's information.
    g.add_factor("p", prior3(T.translation() + Eigen::Vector3d(0.05, 0, 0), 0.05), {pos(k)});
    ids.push_back(k);
    T = T * step_pose;
    const SolveReport r = g.solve_local();
    departures.insert(departures.end(), r.departures.begin(), r.departures.end());
  }
  // Keyframes 2..9 have left a window that now holds 10, 11, 12 (keyframe 1 has no predecessor).
  ASSERT_EQ(departures.size(), 8u);
  Eigen::Matrix<double, 6, 1> expected_information;
  expected_information << Eigen::Vector3d::Constant(1 / (sigma_t * sigma_t)),
      Eigen::Vector3d::Constant(1 / (sigma_r * sigma_r));
  for (std::size_t n = 0; n < departures.size(); ++n) {
    const WindowDeparture& d = departures[n];
    EXPECT_EQ(d.from, ids[n]);
    EXPECT_EQ(d.to, ids[n + 1]);
    const Eigen::Isometry3d expected = g.keyframe(d.from)->pose().inverse() * g.keyframe(d.to)->pose();
    EXPECT_TRUE(d.T_from_to.isApprox(expected, 1e-12));
    ASSERT_TRUE(d.information_from_window) << "departure " << n;
    // The keyframe's own relative factors give it (the fixes are left out): the one to its fixed predecessor,
    // exactly diag(1/σ_t², 1/σ_r²) in the factor's own error (Ceres' quaternion tangent is half the rotation
    // vector; the graph converts), and the one to its successor, which adds a positive semi-definite part.
    const Eigen::Matrix<double, 6, 6> extra = d.information - Eigen::Matrix<double, 6, 6>(expected_information.asDiagonal());
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(extra).eigenvalues().minCoeff();
    EXPECT_GT(smallest, -1e-6 * expected_information.maxCoeff())
        << "departure " << n << "\n" << d.information;
    for (int k = 0; k < 6; ++k) EXPECT_LT(d.information(k, k), 3 * expected_information(k)) << "departure " << n;
  }
}

TEST(FactorGraphWindow, ACorrectionMovesTheNewerKeyframesRigidlyWithTheNewestCorrected) {
  FactorGraph g;
  std::vector<KeyframeId> ids;
  for (int i = 0; i < 4; ++i) {
    KeyframeState st;
    st.position = Eigen::Vector3d(i, 0, 0);
    st.velocity = Eigen::Vector3d(1, 0, 0);
    ids.push_back(g.add_keyframe(st));
  }
  Eigen::Isometry3d T1 = Eigen::Isometry3d::Identity();
  T1.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T1.translation() = Eigen::Vector3d(1, 5, 0);
  g.correct_keyframes({{ids[1], T1}});
  EXPECT_EQ(g.keyframe(ids[0])->position, Eigen::Vector3d::Zero()) << "older keyframes keep their poses";
  EXPECT_TRUE(g.keyframe(ids[1])->pose().isApprox(T1, 1e-12));
  // Keyframes 2 and 3 were 1 and 2 m ahead along x; after a 90° turn they are ahead along y.
  EXPECT_NEAR((g.keyframe(ids[3])->position - Eigen::Vector3d(1, 7, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((g.keyframe(ids[3])->velocity - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-12);
  EXPECT_THROW(g.correct_keyframes({{999, T1}}), std::invalid_argument);
}

}  // namespace

namespace {

// A linear-Gaussian chain: positions tied by noisy steps and by noisy absolute priors. Solved with a 4-keyframe
// window after every keyframe, the window's estimate must equal the batch solution of all factors when old
// keyframes are marginalized, and need not when they are fixed.
std::map<KeyframeId, Eigen::Vector3d> solve_chain(int window, OldKeyframes old, bool batch) {
  SolverSettings s;
  s.window_size = batch ? 1000 : window;
  s.anchor_first_keyframe = false;
  s.old_keyframes = old;
  s.max_iterations = 100;
  s.function_tolerance = 1e-16;
  FactorGraph g(s);
  g.register_family("p", {});
  std::vector<KeyframeId> ids;
  for (int i = 0; i < 20; ++i) {
    const KeyframeId k = g.add_keyframe({});
    const double wobble = 0.003 * std::sin(1.7 * i);
    if (!ids.empty()) g.add_factor("p", step({0.01 + wobble, -wobble, 0.5 * wobble}, 0.001), {pos(ids.back()), pos(k)});
    g.add_factor("p", prior3(Eigen::Vector3d(0.01 * i - wobble, wobble, 0), 0.01), {pos(k)});
    ids.push_back(k);
    if (!batch) g.solve_local();
  }
  g.solve_local();
  std::map<KeyframeId, Eigen::Vector3d> out;
  for (KeyframeId k : ids) out[k] = g.keyframe(k)->position;
  return out;
}

TEST(FactorGraphWindow, MarginalizingOldKeyframesGivesTheBatchEstimateOnALinearGaussianChain) {
  const auto batch = solve_chain(4, OldKeyframes::Fix, true);
  const auto marginalized = solve_chain(4, OldKeyframes::Marginalize, false);
  const auto fixed = solve_chain(4, OldKeyframes::Fix, false);
  double worst_marginalized = 0, worst_fixed = 0;
  for (KeyframeId k = 17; k <= 20; ++k) {  // the final window
    worst_marginalized = std::max(worst_marginalized, (marginalized.at(k) - batch.at(k)).norm());
    worst_fixed = std::max(worst_fixed, (fixed.at(k) - batch.at(k)).norm());
  }
  // The solver's own stopping rule, not the prior, limits the agreement (the prior alone is exact to 1e-9, see
  // test_marginalization).
  EXPECT_LT(worst_marginalized, 1e-8);
  EXPECT_GT(worst_fixed, 1e-5) << "fixing old states loses information: the chain must be able to tell";
}

TEST(FactorGraphWindow, ThePriorReplacesTheFactorsItFoldsAndFollowsACorrection) {
  SolverSettings s;
  s.window_size = 3;  // the first keyframe is anchored: the prior carries that gauge into the window
  s.old_keyframes = OldKeyframes::Marginalize;
  s.function_tolerance = 1e-12;
  FactorGraph g(s);
  g.register_family("p", {});
  FamilyOptions kept;
  kept.marginalize = false;
  g.register_family("kept", kept);
  std::vector<KeyframeId> ids;
  for (int i = 0; i < 8; ++i) {
    const KeyframeId k = g.add_keyframe({});
    if (!ids.empty()) {
      g.add_factor("p", step({1, 0.1 * i, 0}, 0.1), {pos(ids.back()), pos(k)});
      g.add_factor("kept", step({1, 0.1 * i, 0}, 0.2), {pos(ids.back()), pos(k)});
    }
    ids.push_back(k);
    g.solve_local();
  }
  // Window 6, 7, 8: the "p" steps 6→7 and 7→8 remain, the older ones are in the prior; every "kept" step
  // reaching the window stays, with its old end held fixed (5→6), and older ones are freed.
  EXPECT_EQ(g.factor_count("p"), 2u);
  EXPECT_EQ(g.factor_count("marginal_prior"), 1u);
  EXPECT_EQ(g.factor_count("kept"), 3u);
  const SolveReport before = g.solve_local();
  ASSERT_TRUE(before.families.count("marginal_prior"));
  std::map<KeyframeId, Eigen::Vector3d> was;
  for (KeyframeId k : ids) was[k] = g.keyframe(k)->position;
  // A correction moving the chain by a translation: the window follows, the prior with it, and a solve then
  // finds nothing to change (these step factors are translation invariant).
  Eigen::Isometry3d C = Eigen::Isometry3d::Identity();
  C.translation() = Eigen::Vector3d(2, -1, 0.5);
  std::map<KeyframeId, Eigen::Isometry3d> corrected;
  for (int i = 0; i < 5; ++i) corrected[ids[i]] = C * g.keyframe(ids[i])->pose();
  g.correct_keyframes(corrected);
  const SolveReport after = g.solve_local();
  EXPECT_NEAR(after.families.at("marginal_prior").mean_cost, before.families.at("marginal_prior").mean_cost, 1e-9);
  for (KeyframeId k : ids)
    EXPECT_NEAR((g.keyframe(k)->position - was[k] - C.translation()).norm(), 0.0, 1e-6) << "keyframe " << k;
  // Setting a state the prior holds (keyframe 6's position, from the step 5→6) discards it.
  KeyframeState st = *g.keyframe(ids[5]);
  st.position.x() += 1;
  g.set_keyframe_state(st);
  EXPECT_EQ(g.factor_count("marginal_prior"), 0u);
}

}  // namespace
