#pragma once
// The IMU preintegration factor between keyframes i and j: 15 residuals, whitened by the preintegration's square
// root information,
//   r_p = R_iᵀ(p_j − p_i − v_i Δt − ½ g Δt²) − Δp̂(b_i)
//   r_R = Log(ΔR̂(b_i)ᵀ R_iᵀ R_j)
//   r_v = R_iᵀ(v_j − v_i − g Δt) − Δv̂(b_i)
//   r_ba = b_a,j − b_a,i,  r_bg = b_g,j − b_g,i
// where the deltas are corrected to first order for the distance of b_i from the linearization point and
// g = |g|·d with d the gravity direction (a unit vector on ceres::SphereManifold<3>). Jacobians are analytic.
// Parameter blocks, in order: q_i (x, y, z, w), p_i, v_i, ba_i, bg_i, q_j, p_j, v_j, ba_j, bg_j, d.
#include <ceres/sized_cost_function.h>

#include <memory>

#include "preintegration.hpp"

namespace lvio::imu {

class ImuPreintegrationFactor final : public ceres::SizedCostFunction<15, 4, 3, 3, 3, 3, 4, 3, 3, 3, 3, 3> {
 public:
  ImuPreintegrationFactor(std::shared_ptr<const Preintegration> pre, double gravity_magnitude);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  const Preintegration& preintegration() const { return *pre_; }

 private:
  std::shared_ptr<const Preintegration> pre_;
  double g_;
  Matrix15 sqrt_info_;
};

}  // namespace lvio::imu
