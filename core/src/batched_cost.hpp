#pragma once
// Several factors of one family on the same parameter blocks, solved as one Ceres residual block. Ceres' work per
// residual block (preparing, writing and multiplying block Jacobians) outweighs a small factor's own evaluation, and
// a window holds thousands of such factors that share their blocks: a keyframe pair's lidar point factors, a
// landmark's left and right observations in one keyframe.
//
// Each member keeps its family's loss ρ (weight and kernel), applied here rather than by Ceres, which allows one loss
// per block only. Member i with residual r_i, s_i = ‖r_i‖², enters as
//     r̃_i = √g(s_i) · r_i,   g(s) = ρ(s) / s,
// so ‖r̃_i‖² = ρ(s_i): the cost, and with the exact Jacobian of r̃_i the gradient, are those of the members added
// one by one with ρ as their loss, and so is the minimum. Where ρ is linear (Huber's inner region, the plain
// squared loss) r̃_i is w·r_i and nothing differs; beyond it Gauss-Newton's curvature is that of r̃_i instead of
// Ceres' Triggs correction.
#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <vector>

namespace lvio {

class BatchedCost final : public ceres::CostFunction {
 public:
  static constexpr std::size_t kMaxBlocks = 16;
  // Every member has the same parameter block sizes; `loss` may be null (the squared loss). Neither is owned.
  BatchedCost(std::vector<const ceres::CostFunction*> members, const ceres::LossFunction* loss);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::vector<const ceres::CostFunction*> members_;
  const ceres::LossFunction* loss_;
};

}  // namespace lvio
