#pragma once
// Schur-complement marginalization: the factors touching the parameter blocks that leave a sliding window become
// one linear Gaussian prior on the blocks they also touch and that stay. The factors are linearized once, at the
// blocks' values when build() runs, and the prior keeps that linearization (first-estimate Jacobians), so later
// solves cannot extract information along directions the marginalized factors never observed (the yaw/position
// gauge of visual-inertial odometry stays unobservable).
//
// Depends on Ceres and Eigen only; the caller maps its own blocks in and the prior's kept_blocks() back.
#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>

#include <Eigen/Core>
#include <memory>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace lvio {

// One parameter block as the solver sees it: its current values (read by build() as the linearization point),
// its ambient size, and its manifold (nullptr = Euclidean). Values and manifold are borrowed, not owned.
struct MarginalBlock {
  const double* values = nullptr;
  int size = 0;
  const ceres::Manifold* manifold = nullptr;
};

class MarginalPrior;

// Collects residual blocks and the blocks to remove, then builds the prior. Nothing is evaluated before build();
// cost functions, losses, manifolds and block values must stay alive until it returns.
class Marginalizer {
 public:
  // Eigenvalues at or below relative_eigen_floor times the largest one are treated as zero when inverting H_mm and
  // when factoring the prior. The floor applies to the Jacobi-scaled matrices (unit diagonal), so it compares
  // directions by how well they are determined, not by their units (a bias block's information can be 1e8 times a
  // position's without the floor wiping the position out).
  explicit Marginalizer(double relative_eigen_floor = 1e-10);

  // Every block a residual uses must be declared, in any order relative to add_residual(). Declaring the same
  // pointer twice with the same size and manifold is harmless; with different ones it throws.
  void add_block(MarginalBlock b);

  // A residual block with cost weight·ρ(‖f(x)‖²)/2 (no loss: ρ(s) = s), as a ceres::Problem with
  // ScaledLoss(loss, weight) would see it. The loss is applied exactly as Ceres' solver does: residual and
  // Jacobian are replaced by the robust-corrected ones, i.e. the sqrt(weight·ρ') scaling plus, where ρ'' > 0,
  // Ceres' second-order (Triggs) correction, so J^T r is the exact gradient weight·ρ'·J_f^T f. Residual blocks
  // that touch no marginalized block are ignored: they stay in the window and must not be counted twice.
  void add_residual(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                    std::vector<const double*> blocks, double weight = 1.0);

  // Marks a declared block for removal. A marked block no residual touches is simply dropped.
  void marginalize(const double* block);

  // Linearizes the residuals touching marginalized blocks at the blocks' current values: with tangent Jacobians
  // J = J_ambient · PlusJacobian(x) (after the loss correction) and residuals r, H = J^T J and b = J^T r, ordered
  // [marginalized m; kept k]. Then H* = H_kk - H_km H_mm^+ H_mk and b* = b_k - H_km H_mm^+ b_m, H_mm^+ from an
  // eigen decomposition with the floor above (any generalized inverse gives the same H*, b* because the columns
  // of H_mk and b_m lie in the range of H_mm), and H* = J*^T J*, r* = the minimum-norm solution of J*^T r* = b*.
  // Marginalized blocks that share no residual with another marginalized block (landmarks) are eliminated one by
  // one first, so their count costs O(count) rather than O(count³); the result is the same.
  // Kept blocks are the unmarked blocks the used residuals touch, in declaration order. Returns nullptr when
  // nothing is kept or the kept blocks receive no information. Throws std::invalid_argument for undeclared blocks
  // or sizes that do not match the cost function, std::runtime_error naming the residual (its add_residual index
  // and type) when its Evaluate fails or yields non-finite values.
  std::shared_ptr<MarginalPrior> build() const;

 private:
  struct Residual {
    const ceres::CostFunction* cost;
    const ceres::LossFunction* loss;
    std::vector<const double*> blocks;
    double weight;
  };
  void accumulate(std::size_t i, const std::vector<int>& offset, Eigen::MatrixXd& H, Eigen::VectorXd& b) const;
  double floor_;
  std::vector<MarginalBlock> blocks_;
  std::unordered_map<const double*, std::size_t> index_;
  std::vector<Residual> residuals_;
  std::unordered_set<const double*> marginalized_;
};

// The linear prior on the kept blocks, a ceres::CostFunction whose parameter blocks are kept_blocks() in order:
//
//   r(x) = r* + J* · [x_1 ⊟ x0_1; ...; x_n ⊟ x0_n]
//
// ⊟ is the block's manifold Minus (plain subtraction when it has none), x0 the linearization point. J* and r*
// stay fixed (first-estimate Jacobians); at x0 the prior's Gauss-Newton Hessian and gradient are exactly H* and
// b*. The Jacobian wrt ambient block i is J*_i · D_i(x) · MinusJacobian(x_i), D_i(x) = ∂(Plus(x_i, δ) ⊟ x0_i)/∂δ
// at δ = 0: times the PlusJacobian Ceres applies this is the exact tangent derivative of r(x) (D_i = I at x0 and
// for Euclidean or subset blocks; SO(3)'s inverse left Jacobian for Ceres' quaternion manifolds; central
// differences of Plus and Minus for any other manifold).
//
// Add it with the blocks' manifolds unchanged, and without giving the Problem ownership (the shared_ptr owns it:
// set Problem::Options::cost_function_ownership = DO_NOT_TAKE_OWNERSHIP, or keep the shared_ptr alive as long as
// the Problem). The manifolds it borrows must outlive it.
class MarginalPrior final : public ceres::CostFunction {
 public:
  struct Kept {
    const double* block;  // the caller's original pointer, only for mapping; never dereferenced by the prior
    const ceres::Manifold* manifold;
    std::vector<double> x0;  // ambient linearization point
    int tangent_size;
  };
  // J: rank × dimension(), r: rank; the columns follow the kept blocks' tangent spaces in order.
  MarginalPrior(std::vector<Kept> kept, Eigen::MatrixXd J, Eigen::VectorXd r);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  const std::vector<const double*>& kept_blocks() const { return pointers_; }
  const std::vector<double>& linearization_point(std::size_t i) const { return kept_[i].x0; }
  const ceres::Manifold* manifold(std::size_t i) const { return kept_[i].manifold; }
  int dimension() const { return static_cast<int>(J_.cols()); }  // total tangent size of the kept blocks
  int rank() const { return num_residuals(); }
  const Eigen::MatrixXd& jacobian() const { return J_; }  // J*
  const Eigen::VectorXd& residual() const { return r_; }  // r*, the prior's residual at x0
  Eigen::MatrixXd hessian() const { return J_.transpose() * J_; }
  Eigen::VectorXd gradient() const { return J_.transpose() * r_; }

 private:
  std::vector<Kept> kept_;
  std::vector<const double*> pointers_;
  std::vector<int> offsets_;
  Eigen::MatrixXd J_;
  Eigen::VectorXd r_;
};

}  // namespace lvio
