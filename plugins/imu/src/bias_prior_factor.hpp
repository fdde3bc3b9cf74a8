#pragma once
// A Gaussian prior on one bias block, r = (b − b̄)/σ. The initializer needs it: without rotation the accelerometer
// cannot tell its bias from the gravity direction, and the prior is what decides the split.
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

namespace lvio::imu {

class BiasPriorFactor final : public ceres::SizedCostFunction<3, 3> {
 public:
  BiasPriorFactor(const Eigen::Vector3d& mean, double sigma) : mean_(mean), inv_sigma_(1.0 / sigma) {}
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    for (int k = 0; k < 3; ++k) r[k] = (x[0][k] - mean_[k]) * inv_sigma_;
    if (J && J[0])
      for (int k = 0; k < 9; ++k) J[0][k] = (k % 4 == 0) ? inv_sigma_ : 0.0;
    return true;
  }

 private:
  Eigen::Vector3d mean_;
  double inv_sigma_;
};

}  // namespace lvio::imu
