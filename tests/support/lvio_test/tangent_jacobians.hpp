#pragma once
// Checks a cost function's analytic Jacobians against central differences taken in the tangent space of each
// block (Ceres' EigenQuaternionManifold for rotations), the space the solver actually steps in.
#include <gtest/gtest.h>

#include <ceres/cost_function.h>
#include <ceres/manifold.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

namespace lvio::test {

// Tangent-space Jacobian of `f` at `blocks` by central differences, and the analytic one mapped through Ceres'
// own PlusJacobian; both are compared block by block.
inline void expect_tangent_jacobians_match(const ceres::CostFunction& f, std::vector<std::vector<double>> blocks,
                                    const std::vector<bool>& is_rotation) {
  const ceres::EigenQuaternionManifold quat;
  const int nr = f.num_residuals();
  std::vector<const double*> ptrs;
  for (auto& b : blocks) ptrs.push_back(b.data());
  std::vector<std::vector<double>> jac(blocks.size());
  std::vector<double*> jptrs;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    jac[i].assign(static_cast<std::size_t>(nr) * blocks[i].size(), 0.0);
    jptrs.push_back(jac[i].data());
  }
  std::vector<double> r0(static_cast<std::size_t>(nr));
  ASSERT_TRUE(f.Evaluate(ptrs.data(), r0.data(), jptrs.data()));
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const int ambient = static_cast<int>(blocks[i].size());
    const int tangent = is_rotation[i] ? 3 : ambient;
    Eigen::MatrixXd analytic(nr, tangent), numeric(nr, tangent);
    const Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jac[i].data(), nr,
                                                                                                ambient);
    if (is_rotation[i]) {
      Eigen::Matrix<double, 4, 3, Eigen::RowMajor> P;
      ASSERT_TRUE(quat.PlusJacobian(blocks[i].data(), P.data()));
      analytic = J * P;
    } else {
      analytic = J;
    }
    const std::vector<double> x0 = blocks[i];
    for (int k = 0; k < tangent; ++k) {
      const double h = 1e-6 * std::max(1.0, is_rotation[i] ? 1.0 : std::abs(x0[static_cast<std::size_t>(k)]));
      std::vector<double> rp(static_cast<std::size_t>(nr)), rm(static_cast<std::size_t>(nr));
      for (double sign : {1.0, -1.0}) {
        std::vector<double> delta(static_cast<std::size_t>(tangent), 0.0);
        delta[static_cast<std::size_t>(k)] = sign * h;
        if (is_rotation[i]) {
          quat.Plus(x0.data(), delta.data(), blocks[i].data());
        } else {
          for (int a = 0; a < ambient; ++a) blocks[i][static_cast<std::size_t>(a)] = x0[static_cast<std::size_t>(a)] + delta[static_cast<std::size_t>(a)];
        }
        ASSERT_TRUE(f.Evaluate(ptrs.data(), sign > 0 ? rp.data() : rm.data(), nullptr));
      }
      blocks[i] = x0;
      for (int r = 0; r < nr; ++r)
        numeric(r, k) = (rp[static_cast<std::size_t>(r)] - rm[static_cast<std::size_t>(r)]) / (2 * h);
    }
    const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff() / scale, 1e-6)
        << "block " << i << "\nanalytic\n" << analytic << "\nnumeric\n" << numeric;
  }
}

inline std::vector<double> quat_block(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.rotation());
  return {q.x(), q.y(), q.z(), q.w()};
}
inline std::vector<double> vec_block(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace lvio::test
