#include "robust_loss.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lvio {

void validate_family_options(const std::string& name, const FamilyOptions& o) {
  if (!(o.weight >= 0.0) || !std::isfinite(o.weight))
    throw std::invalid_argument("factor family '" + name + "': weight must be a finite number >= 0");
  if (o.loss != RobustLoss::None && !(o.loss_scale > 0.0))
    throw std::invalid_argument("factor family '" + name + "': loss_scale must be > 0");
}

std::unique_ptr<ceres::LossFunction> family_loss(const FamilyOptions& o) {
  ceres::LossFunction* base = nullptr;
  if (o.loss == RobustLoss::Huber) base = new ceres::HuberLoss(o.loss_scale);
  if (o.loss == RobustLoss::Cauchy) base = new ceres::CauchyLoss(o.loss_scale);
  if (o.weight == 1.0 && !base) return nullptr;
  // A null base is the squared loss, so ScaledLoss alone is w·s.
  return std::make_unique<ceres::ScaledLoss>(base, o.weight, ceres::TAKE_OWNERSHIP);
}

std::map<std::string, FamilyStats> family_stats(const std::vector<std::pair<const std::string*, double>>& costs,
                                                const FamilyLosses& losses) {
  std::map<std::string, FamilyStats> stats;
  double total_weighted = 0;
  // Costs come in runs of one family, named by one string: the lookups are made when the name changes.
  const std::string* last = nullptr;
  const ceres::LossFunction* loss = nullptr;
  FamilyStats* current = nullptr;
  for (const auto& [family, cost] : costs) {
    if (family != last && (!last || *family != *last)) {
      loss = losses.at(*family).get();
      current = &stats[*family];
    }
    last = family;
    // What Ceres' apply_loss evaluation gives, ½ρ(s) at s = ‖f‖² = 2·cost, without evaluating the factor again.
    double weighted = cost;
    if (loss) {
      double rho[3];
      loss->Evaluate(2.0 * cost, rho);
      weighted = 0.5 * rho[0];
    }
    FamilyStats& s = *current;
    s.count += 1;
    s.mean_cost += cost;
    s.max_cost = std::max(s.max_cost, cost);
    s.weighted_cost += weighted;
    total_weighted += weighted;
  }
  for (auto& [family, s] : stats) {
    s.mean_cost /= std::max(1, s.count);
    s.chi2_share = total_weighted > 0 ? s.weighted_cost / total_weighted : 0.0;
  }
  return stats;
}

std::map<std::string, FamilyStats> family_stats(const ceres::Problem& problem,
                                                const std::vector<std::pair<std::string, ceres::ResidualBlockId>>& blocks,
                                                const FamilyLosses& losses) {
  std::vector<std::pair<const std::string*, double>> costs;
  costs.reserve(blocks.size());
  for (const auto& [family, id] : blocks) {
    double cost = 0;
    problem.EvaluateResidualBlock(id, false, &cost, nullptr, nullptr);
    costs.emplace_back(&family, cost);
  }
  return family_stats(costs, losses);
}

std::map<std::string, std::unique_ptr<ceres::LossFunction>> family_losses(
    const std::map<std::string, FamilyOptions>& families) {
  std::map<std::string, std::unique_ptr<ceres::LossFunction>> losses;
  for (const auto& [name, o] : families) losses.emplace(name, family_loss(o));
  return losses;
}

ceres::Problem::Options borrowing_problem_options() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

ceres::Solver::Options solver_options(int max_iterations, double function_tolerance, int num_threads) {
  ceres::Solver::Options o;
  const bool sparse = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
                      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE);
  o.linear_solver_type = sparse ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = function_tolerance;
  o.num_threads = num_threads;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

}  // namespace lvio
