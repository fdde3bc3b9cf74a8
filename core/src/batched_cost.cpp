#include "batched_cost.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lvio {

BatchedCost::BatchedCost(std::vector<const ceres::CostFunction*> members, const ceres::LossFunction* loss)
    : members_(std::move(members)), loss_(loss) {
  if (members_.empty()) throw std::invalid_argument("BatchedCost: no members");
  if (members_.front()->parameter_block_sizes().size() > kMaxBlocks)
    throw std::invalid_argument("BatchedCost: more than " + std::to_string(kMaxBlocks) + " parameter blocks");
  *mutable_parameter_block_sizes() = members_.front()->parameter_block_sizes();
  int rows = 0;
  for (const ceres::CostFunction* m : members_) {
    if (m->parameter_block_sizes() != parameter_block_sizes())
      throw std::invalid_argument("BatchedCost: members on different parameter block sizes");
    rows += m->num_residuals();
  }
  set_num_residuals(rows);
}

bool BatchedCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const std::vector<int32_t>& sizes = parameter_block_sizes();
  const std::size_t blocks = sizes.size();
  std::array<double*, kMaxBlocks> member_jacobians{};
  int row = 0;
  for (std::size_t index = 0; index < members_.size(); ++index) {
    // Members are separate heap objects, factors made at different times: the next one is fetched while this one
    // evaluates, as waiting for it took longer than the loss below.
    if (index + 1 < members_.size()) __builtin_prefetch(members_[index + 1]);
    const ceres::CostFunction* m = members_[index];
    const int n = m->num_residuals();
    double* r = residuals + row;
    // Block j's Jacobian is row-major, num_residuals × sizes[j]: a member's rows are a contiguous slice of it.
    if (jacobians)
      for (std::size_t j = 0; j < blocks; ++j) member_jacobians[j] = jacobians[j] ? jacobians[j] + row * sizes[j] : nullptr;
    if (!m->Evaluate(parameters, r, jacobians ? member_jacobians.data() : nullptr)) return false;
    row += n;
    if (!loss_) continue;

    double s = 0;
    for (int i = 0; i < n; ++i) s += r[i] * r[i];
    double rho[3];
    loss_->Evaluate(s, rho);
    // g = ρ/s and g' = (ρ'·s − ρ)/s², with their limits ρ' and ρ''/2 where s is too small for the quotients.
    const bool small = s < 1e-10;
    const double g = small ? rho[1] : rho[0] / s;
    const double dg = small ? 0.5 * rho[2] : (rho[1] * s - rho[0]) / (s * s);
    if (!(g > 0) || !std::isfinite(g) || !std::isfinite(dg)) return false;
    const double a = std::sqrt(g), c = dg / a;
    for (std::size_t j = 0; jacobians && j < blocks; ++j) {
      double* J = member_jacobians[j];
      if (!J) continue;
      const int w = sizes[j];
      if (c == 0) {  // ρ linear here: the Jacobian is only scaled
        if (a != 1)
          for (int k = 0; k < n * w; ++k) J[k] *= a;
        continue;
      }
      for (int k = 0; k < w; ++k) {
        double rJ = 0;  // (rᵀJ)_k
        for (int i = 0; i < n; ++i) rJ += r[i] * J[i * w + k];
        for (int i = 0; i < n; ++i) J[i * w + k] = a * J[i * w + k] + c * r[i] * rJ;
      }
    }
    if (a != 1)
      for (int i = 0; i < n; ++i) r[i] *= a;
  }
  return true;
}

}  // namespace lvio
