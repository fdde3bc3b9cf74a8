// A batch of factors with their family's loss applied inside it is, to Ceres, the same problem as the factors added
// one by one with that loss: the same cost, the same gradient, the same minimum.
#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include <memory>
#include <random>

#include "batched_cost.hpp"

namespace {
using namespace lvio;

// r = (A·x + b) / σ on a 2-vector and a 3-vector: a small linear factor of two blocks with two residuals.
struct Linear {
  Eigen::Matrix<double, 2, 2> A;
  Eigen::Matrix<double, 2, 3> B;
  Eigen::Vector2d b;
  template <class T>
  bool operator()(const T* x, const T* y, T* r) const {
    for (int i = 0; i < 2; ++i)
      r[i] = A(i, 0) * x[0] + A(i, 1) * x[1] + B(i, 0) * y[0] + B(i, 1) * y[1] + B(i, 2) * y[2] + b(i);
    return true;
  }
};

struct Scalar {
  template <class T>
  bool operator()(const T* x, T* r) const {
    r[0] = x[0];
    return true;
  }
};

std::vector<std::unique_ptr<ceres::CostFunction>> members(int n, unsigned seed, double outlier) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0, 1);
  std::vector<std::unique_ptr<ceres::CostFunction>> out;
  for (int k = 0; k < n; ++k) {
    Linear f;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) f.A(i, j) = N(rng);
      for (int j = 0; j < 3; ++j) f.B(i, j) = N(rng);
      f.b(i) = N(rng) + (k == 0 ? outlier : 0.0);
    }
    out.push_back(std::make_unique<ceres::AutoDiffCostFunction<Linear, 2, 2, 3>>(new Linear(f)));
  }
  return out;
}

std::vector<const ceres::CostFunction*> raw(const std::vector<std::unique_ptr<ceres::CostFunction>>& v) {
  std::vector<const ceres::CostFunction*> out;
  for (const auto& f : v) out.push_back(f.get());
  return out;
}

// The batch's cost ½‖r̃‖² and gradient J̃ᵀr̃ against Σ ½ρ(sᵢ) and Σ ρ'(sᵢ)·Jᵢᵀrᵢ of its members.
void expect_same_cost_and_gradient(const ceres::LossFunction* loss, double outlier) {
  const auto m = members(5, 7, outlier);
  const BatchedCost batch(raw(m), loss);
  ASSERT_EQ(batch.num_residuals(), 10);
  double x[2] = {0.3, -0.2}, y[3] = {0.1, 0.5, -0.4};
  const double* params[2] = {x, y};

  double r[10], Jx[20], Jy[30];
  double* J[2] = {Jx, Jy};
  ASSERT_TRUE(batch.Evaluate(params, r, J));
  double cost = 0;
  Eigen::Matrix<double, 5, 1> grad = Eigen::Matrix<double, 5, 1>::Zero();
  for (int i = 0; i < 10; ++i) {
    cost += 0.5 * r[i] * r[i];
    for (int k = 0; k < 2; ++k) grad(k) += Jx[i * 2 + k] * r[i];
    for (int k = 0; k < 3; ++k) grad(2 + k) += Jy[i * 3 + k] * r[i];
  }

  double expected_cost = 0;
  Eigen::Matrix<double, 5, 1> expected_grad = Eigen::Matrix<double, 5, 1>::Zero();
  for (const auto& f : m) {
    double ri[2], jx[4], jy[6];
    double* ji[2] = {jx, jy};
    ASSERT_TRUE(f->Evaluate(params, ri, ji));
    const double s = ri[0] * ri[0] + ri[1] * ri[1];
    double rho[3] = {s, 1, 0};
    if (loss) loss->Evaluate(s, rho);
    expected_cost += 0.5 * rho[0];
    for (int i = 0; i < 2; ++i) {
      for (int k = 0; k < 2; ++k) expected_grad(k) += rho[1] * jx[i * 2 + k] * ri[i];
      for (int k = 0; k < 3; ++k) expected_grad(2 + k) += rho[1] * jy[i * 3 + k] * ri[i];
    }
  }
  EXPECT_NEAR(cost, expected_cost, 1e-10 * (1 + expected_cost));
  EXPECT_LT((grad - expected_grad).norm(), 1e-9 * (1 + expected_grad.norm())) << grad.transpose() << "\n"
                                                                              << expected_grad.transpose();
}

TEST(BatchedCost, CostAndGradientAreTheMembersWithTheirLoss) {
  const ceres::HuberLoss huber(1.0);
  const ceres::CauchyLoss cauchy(1.0);
  const ceres::ScaledLoss scaled_huber(new ceres::HuberLoss(0.5), 3.0, ceres::TAKE_OWNERSHIP);
  const ceres::ScaledLoss weight_only(nullptr, 0.25, ceres::DO_NOT_TAKE_OWNERSHIP);
  for (double outlier : {0.0, 30.0}) {
    SCOPED_TRACE(outlier);
    expect_same_cost_and_gradient(nullptr, outlier);
    expect_same_cost_and_gradient(&huber, outlier);
    expect_same_cost_and_gradient(&cauchy, outlier);
    expect_same_cost_and_gradient(&scaled_huber, outlier);
    expect_same_cost_and_gradient(&weight_only, outlier);
  }
}

TEST(BatchedCost, JacobianIsTheDerivativeOfItsResidual) {
  const ceres::CauchyLoss cauchy(0.5);
  const auto m = members(3, 11, 20.0);
  BatchedCost batch(raw(m), &cauchy);
  double x[2] = {0.3, -0.2}, y[3] = {0.1, 0.5, -0.4};
  double r[6], Jx[12], Jy[18];
  double* J[2] = {Jx, Jy};
  const double* params[2] = {x, y};
  ASSERT_TRUE(batch.Evaluate(params, r, J));
  const double h = 1e-6;
  for (int block = 0; block < 2; ++block) {
    double* p = block == 0 ? x : y;
    const int w = block == 0 ? 2 : 3;
    for (int k = 0; k < w; ++k) {
      double rp[6], rm[6];
      const double keep = p[k];
      p[k] = keep + h;
      ASSERT_TRUE(batch.Evaluate(params, rp, nullptr));
      p[k] = keep - h;
      ASSERT_TRUE(batch.Evaluate(params, rm, nullptr));
      p[k] = keep;
      for (int i = 0; i < 6; ++i)
        EXPECT_NEAR((block == 0 ? Jx : Jy)[i * w + k], (rp[i] - rm[i]) / (2 * h), 1e-6) << block << k << i;
    }
  }
}

TEST(BatchedCost, SolvesToTheMinimumOfTheMembersAddedOneByOne) {
  const ceres::HuberLoss huber(0.5);
  const auto m = members(8, 3, 25.0);
  auto solve = [&](bool batched) {
    std::vector<double> x = {0, 0}, y = {0, 0, 0};
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    BatchedCost batch(raw(m), &huber);
    if (batched) {
      problem.AddResidualBlock(&batch, nullptr, x.data(), y.data());
    } else {
      for (const auto& f : m)
        problem.AddResidualBlock(f.get(), const_cast<ceres::HuberLoss*>(&huber), x.data(), y.data());
    }
    ceres::Solver::Options o;
    o.function_tolerance = 1e-16;
    o.gradient_tolerance = 1e-16;
    o.parameter_tolerance = 1e-16;
    o.max_num_iterations = 200;
    ceres::Solver::Summary summary;
    ceres::Solve(o, &problem, &summary);
    x.insert(x.end(), y.begin(), y.end());
    return std::make_pair(x, summary.final_cost);
  };
  const auto [a, cost_a] = solve(false);
  const auto [b, cost_b] = solve(true);
  EXPECT_NEAR(cost_a, cost_b, 1e-9);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], 1e-6) << k;
}

TEST(BatchedCost, RejectsMembersOnDifferentBlocks) {
  auto a = std::make_unique<ceres::AutoDiffCostFunction<Linear, 2, 2, 3>>(new Linear{});
  auto b = std::make_unique<ceres::AutoDiffCostFunction<Scalar, 1, 1>>(new Scalar{});
  EXPECT_THROW(BatchedCost({a.get(), b.get()}, nullptr), std::invalid_argument);
  EXPECT_THROW(BatchedCost({}, nullptr), std::invalid_argument);
}

}  // namespace
