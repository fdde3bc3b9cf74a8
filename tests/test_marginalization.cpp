#include "lvio/marginalization.hpp"

#include <gtest/gtest.h>

#include <ceres/ceres.h>
#include <ceres/product_manifold.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "lvio_test/tangent_jacobians.hpp"

namespace lvio {
namespace {

using Blocks = std::vector<std::vector<double>>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
const ceres::EigenQuaternionManifold kQuat;
const ceres::EuclideanManifold<3> kEuclid3;
const ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>> kPose;

// r = Σ A_i·x_i - c.
class LinearCost final : public ceres::CostFunction {
 public:
  LinearCost(std::vector<Eigen::MatrixXd> A, Eigen::VectorXd c) : A_(std::move(A)), c_(std::move(c)) {
    set_num_residuals(static_cast<int>(c_.size()));
    for (const auto& a : A_) mutable_parameter_block_sizes()->push_back(static_cast<int32_t>(a.cols()));
  }
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    Eigen::Map<Eigen::VectorXd> res(r, c_.size());
    res = -c_;
    for (std::size_t i = 0; i < A_.size(); ++i) {
      res += A_[i] * Eigen::Map<const Eigen::VectorXd>(x[i], A_[i].cols());
      if (J != nullptr && J[i] != nullptr) Eigen::Map<RowMajor>(J[i], A_[i].rows(), A_[i].cols()) = A_[i];
    }
    return true;
  }

 private:
  std::vector<Eigen::MatrixXd> A_;
  Eigen::VectorXd c_;
};

// r = L·[2·vec(dq⁻¹·q_i⁻¹·q_j); q_i⁻¹·(p_j - p_i) - dp], and the absolute r = L·[2·vec(q̂⁻¹·q); p - p̂].
struct RelPose {
  Eigen::Quaterniond dq;
  Eigen::Vector3d dp;
  Eigen::Matrix<double, 6, 6> L;
  template <class T>
  bool operator()(const T* qi, const T* pi, const T* qj, const T* pj, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> Qi(qi), Qj(qj);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> Pi(pi), Pj(pj);
    Eigen::Matrix<T, 6, 1> v;
    v << T(2) * (dq.cast<T>().conjugate() * Qi.conjugate() * Qj).vec(), Qi.conjugate() * (Pj - Pi) - dp.cast<T>();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(r);
    out = L.cast<T>() * v;
    return true;
  }
  template <class T>  // one 7-vector pose block [q; p] per keyframe
  bool operator()(const T* a, const T* b, T* r) const { return (*this)(a, a + 4, b, b + 4, r); }
};
struct AbsPose {
  RelPose rel;
  template <class T>
  bool operator()(const T* q, const T* p, T* r) const {
    const T identity[7] = {T(0), T(0), T(0), T(1), T(0), T(0), T(0)};
    return rel(identity, identity + 4, q, p, r);
  }
  template <class T>
  bool operator()(const T* a, T* r) const { return (*this)(a, a + 4, r); }
};

struct FailingCost final : public ceres::SizedCostFunction<1, 2> {
  bool Evaluate(double const* const*, double*, double**) const override { return false; }
};

struct Factor {
  std::unique_ptr<ceres::CostFunction> cost;
  std::unique_ptr<ceres::LossFunction> loss;  // what the Marginalizer gets, with `weight`
  double weight;
  std::vector<int> blocks;
  std::unique_ptr<ceres::LossFunction> scaled;  // the same for Ceres: ScaledLoss(loss, weight)
};

struct Graph {
  Blocks x;
  std::vector<const ceres::Manifold*> manifold;
  std::vector<Factor> factors;

  void add(ceres::CostFunction* c, std::vector<int> b, ceres::LossFunction* loss = nullptr, double w = 1) {
    auto* scaled = new ceres::ScaledLoss(loss, w, ceres::DO_NOT_TAKE_OWNERSHIP);
    factors.push_back({std::unique_ptr<ceres::CostFunction>(c), std::unique_ptr<ceres::LossFunction>(loss), w,
                       std::move(b), std::unique_ptr<ceres::LossFunction>(scaled)});
  }
  void set_manifolds(ceres::Problem& p, Blocks& values) const {
    for (std::size_t i = 0; i < values.size(); ++i)
      if (manifold[i] != nullptr && p.HasParameterBlock(values[i].data()))
        p.SetManifold(values[i].data(), const_cast<ceres::Manifold*>(manifold[i]));
  }
  bool touches(const Factor& f, const std::set<int>& m) const {
    for (int b : f.blocks)
      if (m.count(b)) return true;
    return false;
  }
  // The factors that touch `m` (or, with touching = false, those that do not) on `values`.
  void add_to(ceres::Problem& p, Blocks& values, const std::set<int>& m, bool touching) const {
    for (const Factor& f : factors) {
      if (touches(f, m) != touching) continue;
      std::vector<double*> ptrs;
      for (int b : f.blocks) ptrs.push_back(values[static_cast<std::size_t>(b)].data());
      p.AddResidualBlock(f.cost.get(), f.scaled.get(), ptrs);
    }
    set_manifolds(p, values);
  }
  std::shared_ptr<MarginalPrior> prior(const Blocks& at, const std::set<int>& m) const {
    Marginalizer marg;
    for (std::size_t i = 0; i < at.size(); ++i)
      marg.add_block({at[i].data(), static_cast<int>(at[i].size()), manifold[i]});
    for (const Factor& f : factors) {
      std::vector<const double*> ptrs;
      for (int b : f.blocks) ptrs.push_back(at[static_cast<std::size_t>(b)].data());
      marg.add_residual(f.cost.get(), f.loss.get(), ptrs, f.weight);
    }
    for (int b : m) marg.marginalize(at[static_cast<std::size_t>(b)].data());
    return marg.build();
  }
  // [the factors not touching m + the prior] on `values`, the prior's blocks mapped from `at` to `values`.
  void add_reduced(ceres::Problem& p, Blocks& values, const Blocks& at, const std::set<int>& m,
                   MarginalPrior& prior) const {
    add_to(p, values, m, false);
    std::vector<double*> ptrs;
    for (const double* k : prior.kept_blocks())
      for (std::size_t i = 0; i < at.size(); ++i)
        if (at[i].data() == k) ptrs.push_back(values[i].data());
    p.AddResidualBlock(&prior, nullptr, ptrs);
    set_manifolds(p, values);
  }
};

ceres::Problem::Options borrowed() {
  ceres::Problem::Options o;
  o.cost_function_ownership = o.loss_function_ownership = o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

// The tangent-space residual and Jacobian of a problem over `blocks` in that order, loss applied.
std::pair<Eigen::VectorXd, Eigen::MatrixXd> linearize(ceres::Problem& p, const std::vector<double*>& blocks,
                                                      bool apply_loss = true) {
  ceres::Problem::EvaluateOptions o;
  o.parameter_blocks = blocks;
  o.apply_loss_function = apply_loss;
  std::vector<double> r;
  ceres::CRSMatrix crs;
  EXPECT_TRUE(p.Evaluate(o, nullptr, &r, nullptr, &crs));
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int i = 0; i < crs.num_rows; ++i)
    for (int k = crs.rows[i]; k < crs.rows[i + 1]; ++k) J(i, crs.cols[k]) = crs.values[k];
  return {Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size())), J};
}

// Gauss-Newton on every block of the problem; returns the last step's norm.
double gauss_newton(ceres::Problem& p, int iterations) {
  std::vector<double*> blocks;
  p.GetParameterBlocks(&blocks);
  double norm = 0;
  for (int it = 0; it < iterations; ++it) {
    const auto [r, J] = linearize(p, blocks);
    const Eigen::VectorXd step = J.colPivHouseholderQr().solve(-r);
    norm = step.norm();
    int off = 0;
    for (double* b : blocks) {
      std::vector<double> moved(static_cast<std::size_t>(p.ParameterBlockSize(b)));
      if (const ceres::Manifold* m = p.GetManifold(b)) {
        m->Plus(b, step.data() + off, moved.data());
        std::copy(moved.begin(), moved.end(), b);
      } else {
        for (std::size_t i = 0; i < moved.size(); ++i) b[i] += step[off + static_cast<int>(i)];
      }
      off += p.ParameterBlockTangentSize(b);
    }
    if (norm < 1e-13) break;
  }
  return norm;
}

// The Schur complement by hand: Ceres' own linearization of the factors touching m, dense, pseudo-inverse.
std::pair<Eigen::MatrixXd, Eigen::VectorXd> dense_schur(const Graph& g, Blocks& at, const std::set<int>& m,
                                                        const std::vector<int>& kept, bool apply_loss = true) {
  ceres::Problem p(borrowed());
  g.add_to(p, at, m, true);
  std::vector<double*> order;
  Eigen::Index nm = 0;
  for (int i : m) {
    order.push_back(at[static_cast<std::size_t>(i)].data());
    nm += p.ParameterBlockTangentSize(order.back());
  }
  for (int i : kept) order.push_back(at[static_cast<std::size_t>(i)].data());
  const auto [r, J] = linearize(p, order, apply_loss);
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::VectorXd b = J.transpose() * r;
  const Eigen::Index nk = H.rows() - nm;
  const Eigen::MatrixXd G = H.topLeftCorner(nm, nm).completeOrthogonalDecomposition().pseudoInverse();
  return {H.bottomRightCorner(nk, nk) - H.bottomLeftCorner(nk, nm) * G * H.topRightCorner(nm, nk),
          b.tail(nk) - H.bottomLeftCorner(nk, nm) * G * b.head(nm)};
}

double max_diff(const Blocks& a, const Blocks& b, int from) {
  double d = 0;
  for (std::size_t i = static_cast<std::size_t>(from); i < a.size(); ++i)
    for (std::size_t k = 0; k < a[i].size(); ++k) d = std::max(d, std::abs(a[i][k] - b[i][k]));
  return d;
}

Eigen::MatrixXd rnd(std::mt19937& rng, int r, int c) {
  std::uniform_real_distribution<double> u(-1, 1);
  return Eigen::MatrixXd::NullaryExpr(r, c, [&] { return u(rng); });
}
Eigen::MatrixXd sqrt_info(std::mt19937& rng, int n, double s) {
  return s * (Eigen::MatrixXd::Identity(n, n) + 0.3 * rnd(rng, n, n));
}

// A chain of six vector blocks with absolute, relative, loop and three-block linear factors.
Graph linear_chain(std::mt19937& rng) {
  Graph g;
  const std::vector<int> size = {2, 3, 2, 3, 2, 3};
  for (int s : size) g.x.push_back(std::vector<double>(static_cast<std::size_t>(s), 0.0));
  g.manifold.assign(size.size(), nullptr);
  const auto rel = [&](int i, int j) {
    const Eigen::MatrixXd L = sqrt_info(rng, size[j], 2), M = rnd(rng, size[j], size[i]);
    g.add(new LinearCost({-L * M, L}, rnd(rng, size[j], 1)), {i, j});
  };
  g.add(new LinearCost({sqrt_info(rng, 2, 3)}, rnd(rng, 2, 1)), {0});
  for (int i = 0; i + 1 < 6; ++i) rel(i, i + 1);
  rel(1, 4);
  g.add(new LinearCost({sqrt_info(rng, 3, 1)}, rnd(rng, 3, 1)), {3});
  g.add(new LinearCost({rnd(rng, 2, 2), rnd(rng, 2, 2), rnd(rng, 2, 3)}, rnd(rng, 2, 1)), {0, 2, 5});
  return g;
}

TEST(Marginalization, LinearPriorIsExactWhereverItIsLinearized) {
  std::mt19937 rng(3);
  Graph g = linear_chain(rng);
  const std::set<int> m = {0, 1};
  Blocks full = g.x;
  ceres::Problem p_full(borrowed());
  g.add_to(p_full, full, m, true);
  g.add_to(p_full, full, m, false);
  gauss_newton(p_full, 3);

  Blocks at = full;
  for (auto& b : at)
    for (double& v : b) v += 3 * rnd(rng, 1, 1)(0);
  const auto prior = g.prior(at, m);
  ASSERT_NE(prior, nullptr);
  EXPECT_EQ(prior->kept_blocks(), (std::vector<const double*>{at[2].data(), at[4].data(), at[5].data()}));
  EXPECT_EQ(prior->dimension(), 2 + 2 + 3);
  EXPECT_EQ(prior->rank(), 11 - 5);  // rows of the five factors touching x0, x1 less the 5 dimensions they lose

  Blocks reduced = g.x;
  ceres::Problem p_red(borrowed());
  g.add_reduced(p_red, reduced, at, m, *prior);
  gauss_newton(p_red, 3);
  EXPECT_LT(max_diff(reduced, full, 2), 1e-9);
}

// Four poses (quaternion + position blocks) tied by an absolute and five relative factors, some robust or weighted.
Graph pose_graph(std::mt19937& rng, Blocks& truth) {
  Graph g;
  std::vector<Eigen::Isometry3d> T(4);
  for (auto& t : T) {
    t = Eigen::Translation3d(Eigen::Vector3d(2 * rnd(rng, 3, 1))) *
        Eigen::AngleAxisd(1.2, Eigen::Vector3d(rnd(rng, 3, 1).normalized()));
    truth.push_back(test::quat_block(t));
    truth.push_back(test::vec_block(t.translation()));
    g.manifold.insert(g.manifold.end(), {&kQuat, nullptr});
  }
  const auto noisy = [&](const Eigen::Isometry3d& d) {
    return RelPose{Eigen::Quaterniond(d.rotation()) * Eigen::Quaterniond(1, 0.03, -0.02, 0.025).normalized(),
                   d.translation() + 0.05 * rnd(rng, 3, 1), sqrt_info(rng, 6, 10)};
  };
  const auto rel = [&](int i, int j, ceres::LossFunction* loss, double w) {
    g.add(new ceres::AutoDiffCostFunction<RelPose, 6, 4, 3, 4, 3>(new RelPose(noisy(T[i].inverse() * T[j]))),
          {2 * i, 2 * i + 1, 2 * j, 2 * j + 1}, loss, w);
  };
  g.add(new ceres::AutoDiffCostFunction<AbsPose, 6, 4, 3>(new AbsPose{noisy(T[0])}), {0, 1});
  rel(0, 1, new ceres::CauchyLoss(0.5), 1);
  rel(1, 2, nullptr, 1);
  rel(2, 3, nullptr, 1);
  rel(0, 2, new ceres::TolerantLoss(80, 20), 2.5);  // ρ'' > 0: Ceres' second-order correction applies
  rel(1, 3, nullptr, 0.7);
  g.x = truth;
  for (std::size_t i = 0; i < g.x.size(); i += 2) {
    const Eigen::Vector3d d = 0.1 * rnd(rng, 3, 1);
    kQuat.Plus(truth[i].data(), d.data(), g.x[i].data());
    for (auto& v : g.x[i + 1]) v += 0.2 * rnd(rng, 1, 1)(0);
  }
  return g;
}

TEST(Marginalization, PriorMatchesTheSchurComplementOfCeresOwnLinearization) {
  std::mt19937 rng(5);
  Blocks truth;
  Graph g = pose_graph(rng, truth);
  const std::set<int> m = {0, 1};
  Blocks at = g.x;  // away from the optimum
  const auto prior = g.prior(at, m);
  ASSERT_NE(prior, nullptr);
  ASSERT_EQ(prior->kept_blocks().size(), 4u);
  EXPECT_EQ(prior->rank(), 12);

  const auto schur = [&](bool apply_loss) { return dense_schur(g, at, m, {2, 3, 4, 5}, apply_loss); };
  {  // the second-order correction is large for the tolerant factor: 2·s·ρ''/ρ' well above 0
    const Factor& f = g.factors[4];
    std::vector<const double*> ptrs;
    for (int b : f.blocks) ptrs.push_back(at[static_cast<std::size_t>(b)].data());
    Eigen::VectorXd r(6);
    ASSERT_TRUE(f.cost->Evaluate(ptrs.data(), r.data(), nullptr));
    double rho[3];
    f.loss->Evaluate(r.squaredNorm(), rho);
    EXPECT_GT(2 * r.squaredNorm() * rho[2] / rho[1], 1.0);
  }
  const auto [Hs, bs] = schur(true);
  EXPECT_LT((prior->hessian() - Hs).norm(), 1e-9 * Hs.norm());
  EXPECT_LT((prior->gradient() - bs).norm(), 1e-9 * std::max(1.0, bs.norm()));
  EXPECT_GT((schur(false).first - Hs).norm(), 1e-3 * Hs.norm());  // the losses do matter here

  // Started at the full optimum, the reduced problem stays there; started away, Ceres brings it back.
  Blocks full = g.x;
  ceres::Problem p_full(borrowed());
  g.add_to(p_full, full, m, true);
  g.add_to(p_full, full, m, false);
  ASSERT_LT(gauss_newton(p_full, 50), 1e-10);
  const auto at_opt = g.prior(full, m);
  Blocks reduced = full;
  ceres::Problem p_red(borrowed());
  g.add_reduced(p_red, reduced, full, m, *at_opt);
  EXPECT_LT(gauss_newton(p_red, 1), 1e-9);
  EXPECT_LT(max_diff(reduced, full, 2), 1e-9);
  for (std::size_t i = 2; i < reduced.size(); i += 2) {
    const Eigen::Vector3d d = 0.05 * rnd(rng, 3, 1);
    kQuat.Plus(full[i].data(), d.data(), reduced[i].data());
    for (auto& v : reduced[i + 1]) v += 0.1;
  }
  ceres::Solver::Options opts;
  opts.linear_solver_type = ceres::DENSE_QR;
  opts.function_tolerance = opts.gradient_tolerance = opts.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(opts, &p_red, &summary);
  EXPECT_LT(max_diff(reduced, full, 2), 1e-6) << summary.BriefReport();
}

TEST(Marginalization, PriorJacobiansMatchNumericOnesInTheTangentSpace) {
  std::mt19937 rng(7);
  Blocks truth;
  Graph g = pose_graph(rng, truth);
  g.manifold[3] = &kEuclid3;  // an explicit Euclidean manifold takes the same path as none
  const auto prior = g.prior(g.x, {0, 1});
  ASSERT_NE(prior, nullptr);
  Blocks kept(g.x.begin() + 2, g.x.begin() + 6);
  lvio::test::expect_tangent_jacobians_match(*prior, kept, {true, false, true, false});  // at x0
  for (std::size_t i = 0; i < kept.size(); i += 2) {
    const Eigen::Vector3d d = 0.4 * rnd(rng, 3, 1);
    kQuat.Plus(g.x[i + 2].data(), d.data(), kept[i].data());
    for (auto& v : kept[i + 1]) v += 0.5 * rnd(rng, 1, 1)(0);
  }
  lvio::test::expect_tangent_jacobians_match(*prior, kept, {true, false, true, false});

  // A manifold the prior knows nothing about (one 7-vector pose block) goes through numeric differences.
  Graph h;
  for (int i = 0; i < 3; ++i) {
    h.x.push_back(g.x[2 * i]);
    h.x.back().insert(h.x.back().end(), g.x[2 * i + 1].begin(), g.x[2 * i + 1].end());
    h.manifold.push_back(&kPose);
  }
  const RelPose f{Eigen::Quaterniond(1, 0.1, 0.2, 0.3).normalized(), Eigen::Vector3d(1, 2, 3), sqrt_info(rng, 6, 3)};
  h.add(new ceres::AutoDiffCostFunction<AbsPose, 6, 7>(new AbsPose{f}), {0});
  h.add(new ceres::AutoDiffCostFunction<RelPose, 6, 7, 7>(new RelPose(f)), {0, 1});
  h.add(new ceres::AutoDiffCostFunction<RelPose, 6, 7, 7>(new RelPose(f)), {0, 2});
  const auto p7 = h.prior(h.x, {0});
  ASSERT_NE(p7, nullptr);
  Blocks x = {h.x[1], h.x[2]};
  const Eigen::VectorXd d = 0.3 * rnd(rng, 6, 1);
  for (auto& b : x) kPose.Plus(std::vector<double>(b).data(), d.data(), b.data());
  const int nr = p7->num_residuals();
  std::vector<RowMajor> J(2, RowMajor(nr, 7));
  std::vector<double*> jp = {J[0].data(), J[1].data()};
  std::vector<const double*> xp = {x[0].data(), x[1].data()};
  Eigen::VectorXd r0(nr), rp(nr), rm(nr);
  ASSERT_TRUE(p7->Evaluate(xp.data(), r0.data(), jp.data()));
  for (std::size_t i = 0; i < 2; ++i) {
    RowMajor P(7, 6);
    kPose.PlusJacobian(x[i].data(), P.data());
    Eigen::MatrixXd numeric(nr, 6);
    const std::vector<double> x0 = x[i];
    for (int k = 0; k < 6; ++k) {
      Eigen::VectorXd step = Eigen::VectorXd::Zero(6);
      step[k] = 1e-6;
      kPose.Plus(x0.data(), step.data(), x[i].data());
      p7->Evaluate(xp.data(), rp.data(), nullptr);
      step[k] = -1e-6;
      kPose.Plus(x0.data(), step.data(), x[i].data());
      p7->Evaluate(xp.data(), rm.data(), nullptr);
      numeric.col(k) = (rp - rm) / 2e-6;
    }
    x[i] = x0;
    EXPECT_LT((J[i] * P - numeric).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, numeric.cwiseAbs().maxCoeff()));
  }
}

TEST(Marginalization, LandmarksEliminatedOneByOneGiveTheDenseSchurComplement) {
  std::mt19937 rng(13);
  Graph g;  // frame f = 0 and landmarks 3..7 leave; kept frames 1, 2; landmark 6 is seen once (rank 2 of 3)
  g.x.assign(8, std::vector<double>(3, 0.5));
  g.manifold.assign(8, nullptr);
  const auto M = [&](int rows) { return Eigen::MatrixXd(rnd(rng, rows, 3)); };
  g.add(new LinearCost({sqrt_info(rng, 3, 2)}, rnd(rng, 3, 1)), {0});
  g.add(new LinearCost({M(3), M(3)}, rnd(rng, 3, 1)), {0, 1});
  for (int l = 3; l < 8; ++l) {
    g.add(new LinearCost({M(2), M(2)}, rnd(rng, 2, 1)), {0, l});
    if (l == 7) g.add(new LinearCost({M(2), M(2), M(2)}, rnd(rng, 2, 1)), {0, 2, l});
    if (l < 6) g.add(new LinearCost({M(2), M(2)}, rnd(rng, 2, 1)), {1 + l % 2, l});
  }
  const std::set<int> m = {0, 3, 4, 5, 6, 7};
  const auto prior = g.prior(g.x, m);
  ASSERT_NE(prior, nullptr);
  const auto [Hs, bs] = dense_schur(g, g.x, m, {1, 2});
  EXPECT_LT((prior->hessian() - Hs).norm(), 1e-9 * Hs.norm());
  EXPECT_LT((prior->gradient() - bs).norm(), 1e-9 * bs.norm());
}

TEST(Marginalization, EdgeCases) {
  std::mt19937 rng(9);
  Graph g = linear_chain(rng);
  const auto plain = g.prior(g.x, {0, 1});
  // A marginalized block no residual touches changes nothing; alone, it leaves nothing to keep.
  g.x.push_back({1.0, 2.0});
  g.manifold.push_back(nullptr);
  const auto with_unused = g.prior(g.x, {0, 1, 6});
  ASSERT_NE(with_unused, nullptr);
  EXPECT_LT((with_unused->hessian() - plain->hessian()).norm(), 1e-12 * plain->hessian().norm());
  EXPECT_LT((with_unused->gradient() - plain->gradient()).norm(), 1e-12 * plain->gradient().norm());
  EXPECT_EQ(g.prior(g.x, {6}), nullptr);
  EXPECT_EQ(g.prior(g.x, {0, 1, 2, 3, 4, 5, 6}), nullptr);  // nothing kept

  // Gauge freedom: x0 and x1 seen relative to each other, x0 and x2 only along one direction a, so H_mm lacks
  // the joint shift of x0, x1 normal to a, and the prior is rank one along a.
  Graph gauge;
  gauge.x = {{1, 2}, {3, 4}, {5, 6}};
  gauge.manifold.assign(3, nullptr);
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity(), L = sqrt_info(rng, 2, 2);
  const Eigen::MatrixXd a = rnd(rng, 1, 2);
  gauge.add(new LinearCost({-L, L}, Eigen::Vector2d(0.5, -0.2)), {0, 1});
  gauge.add(new LinearCost({a, -a}, Eigen::VectorXd::Ones(1)), {1, 2});
  gauge.add(new LinearCost({0.7 * a}, Eigen::VectorXd::Constant(1, 0.3)), {0});
  gauge.add(new LinearCost({sqrt_info(rng, 2, 1)}, Eigen::Vector2d(1, 1)), {2});
  const auto gp = gauge.prior(gauge.x, {0, 1});
  ASSERT_NE(gp, nullptr);
  EXPECT_EQ(gp->rank(), 1);
  EXPECT_TRUE(gp->hessian().allFinite() && gp->gradient().allFinite());
  const auto [Hs, bs] = dense_schur(gauge, gauge.x, {0, 1}, {2});
  EXPECT_LT((gp->hessian() - Hs).norm(), 1e-9);
  EXPECT_LT((gp->gradient() - bs).norm(), 1e-9);
  // Only relative factors: the prior keeps the gauge, rank 4 - 2.
  Graph triangle;
  triangle.x = {{1, 2}, {3, 4}, {5, 6}};
  triangle.manifold.assign(3, nullptr);
  for (const auto& [i, j] : {std::pair{0, 1}, {0, 2}, {1, 2}}) {
    const Eigen::MatrixXd Lr = sqrt_info(rng, 2, 3);
    triangle.add(new LinearCost({-Lr, Lr}, rnd(rng, 2, 1)), {i, j});
  }
  const auto tp = triangle.prior(triangle.x, {0});
  ASSERT_NE(tp, nullptr);
  EXPECT_EQ(tp->rank(), 2);

  // A residual that cannot be evaluated is named; an undeclared block is refused.
  Marginalizer marg;
  const FailingCost failing;
  const LinearCost ok({I}, Eigen::Vector2d::Zero()), ok2({I, I}, Eigen::Vector2d::Zero());
  marg.add_block({gauge.x[0].data(), 2, nullptr});
  marg.add_block({gauge.x[1].data(), 2, nullptr});
  marg.add_residual(&ok, nullptr, {gauge.x[1].data()});
  marg.add_residual(&failing, nullptr, {gauge.x[0].data()});
  marg.add_residual(&ok2, nullptr, {gauge.x[0].data(), gauge.x[1].data()});
  marg.marginalize(gauge.x[0].data());
  try {
    marg.build();
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("residual #1 (lvio::(anonymous namespace)::FailingCost)"), std::string::npos)
        << e.what();
  }
  marg.add_residual(&ok, nullptr, {gauge.x[2].data()});
  marg.marginalize(gauge.x[2].data());
  EXPECT_THROW(marg.build(), std::invalid_argument);
}

}  // namespace
}  // namespace lvio
