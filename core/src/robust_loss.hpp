#pragma once
// How a factor family's options enter a Ceres problem, and what its residuals come to after the solve; shared by
// every graph that solves families (the sliding window's FactorGraph, the global PoseGraph). Factors carry their
// whitened residual only: the family's weight and robust kernel are attached here at solve time, so changing
// them takes effect at the next solve.
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <ceres/types.h>

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lvio/factor_graph.hpp"

namespace lvio {

// Throws std::invalid_argument naming the family when the weight is not a finite number >= 0, or a robust
// kernel has no positive scale.
void validate_family_options(const std::string& name, const FamilyOptions& options);

// w·ρ(s) as a Ceres loss, s = ‖r‖²: ScaledLoss(w) around Huber or Cauchy with the family's loss_scale, or w·s
// alone; nullptr (plain squared loss) when w = 1 and there is no kernel.
std::unique_ptr<ceres::LossFunction> family_loss(const FamilyOptions& options);

// Every family's loss by name, for one solve.
std::map<std::string, std::unique_ptr<ceres::LossFunction>> family_losses(
    const std::map<std::string, FamilyOptions>& families);

// What both graphs build their problems and solve with: the graph keeps its cost functions, losses and manifolds
// (shared with plugins and with solves still running), and Ceres solves silently, with sparse normal Cholesky
// where it has a sparse library.
ceres::Problem::Options borrowing_problem_options();
ceres::Solver::Options solver_options(int max_iterations, double function_tolerance, int num_threads);

// FamilyStats of each family from its factors' costs ½‖f‖² at the solution, (family, cost), and the losses they
// were solved with.
using FamilyLosses = std::map<std::string, std::unique_ptr<ceres::LossFunction>>;
std::map<std::string, FamilyStats> family_stats(const std::vector<std::pair<const std::string*, double>>& costs,
                                                const FamilyLosses& losses);
// The same from a problem's residual blocks (family, block), each evaluated once.
std::map<std::string, FamilyStats> family_stats(const ceres::Problem& problem,
                                                const std::vector<std::pair<std::string, ceres::ResidualBlockId>>& blocks,
                                                const FamilyLosses& losses);

}  // namespace lvio
