#include "depth_prior_factor.hpp"

namespace lvio::stereo {

InverseDepthPriorFactor::InverseDepthPriorFactor(double depth, double sigma_depth)
    : inverse_depth_(1.0 / depth), sigma_(sigma_depth / (depth * depth)) {}

bool InverseDepthPriorFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  residuals[0] = (parameters[0][0] - inverse_depth_) / sigma_;
  if (jacobians && jacobians[0]) jacobians[0][0] = 1.0 / sigma_;
  return true;
}

}  // namespace lvio::stereo
