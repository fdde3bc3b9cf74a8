#pragma once
// A depth measured for a landmark by another sensor (the lidar, lidar_depth.hpp), on its inverse depth:
//   r = (ρ − 1/z) / σ_ρ,  σ_ρ = σ_z / z²,
// the first-order image of the depth's standard deviation σ_z in inverse depth, the landmark's parameter. One
// parameter block: the landmark's inverse depth along its host bearing.
#include <ceres/sized_cost_function.h>

namespace lvio::stereo {

class InverseDepthPriorFactor final : public ceres::SizedCostFunction<1, 1> {
 public:
  InverseDepthPriorFactor(double depth, double sigma_depth);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  double inverse_depth() const { return inverse_depth_; }
  double sigma() const { return sigma_; }  // of the inverse depth, 1/m

 private:
  double inverse_depth_;
  double sigma_;
};

}  // namespace lvio::stereo
