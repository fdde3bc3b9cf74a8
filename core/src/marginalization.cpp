#include "lvio/marginalization.hpp"

#include <ceres/types.h>
#include <cxxabi.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <utility>

namespace lvio {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::string type_name(const ceres::CostFunction& cost) {
  const char* mangled = typeid(cost).name();
  int status = 0;
  char* demangled = abi::__cxa_demangle(mangled, nullptr, nullptr, &status);
  std::string name = status == 0 && demangled != nullptr ? demangled : mangled;
  std::free(demangled);
  return name;
}

int tangent_size(int size, const ceres::Manifold* m) { return m != nullptr ? m->TangentSize() : size; }

// Manifolds whose Plus is x + E·δ and whose Minus is its inverse: Minus(Plus(x, δ), x0) = Minus(x, x0) + δ.
template <int... N>
bool is_fixed_euclidean(const ceres::Manifold* m, std::integer_sequence<int, N...>) {
  return ((dynamic_cast<const ceres::EuclideanManifold<N + 1>*>(m) != nullptr) || ...);
}
bool is_linear(const ceres::Manifold* m) {
  return m == nullptr || dynamic_cast<const ceres::SubsetManifold*>(m) != nullptr ||
         dynamic_cast<const ceres::EuclideanManifold<ceres::DYNAMIC>*>(m) != nullptr ||
         is_fixed_euclidean(m, std::make_integer_sequence<int, 16>{});
}

// Both Ceres quaternion manifolds step as q ← Exp(2δ)·q and measure Minus(y, x) = Log(y·x⁻¹)/2, so with
// φ = 2·Minus(x, x0): ∂(Plus(x, δ) ⊟ x0)/∂δ = ½·J_l⁻¹(φ)·2, the inverse left Jacobian of SO(3).
Eigen::Matrix3d inverse_left_jacobian(const Eigen::Vector3d& phi) {
  const double t = phi.norm();
  Eigen::Matrix3d W;
  W << 0, -phi.z(), phi.y(), phi.z(), 0, -phi.x(), -phi.y(), phi.x(), 0;
  const double c = t < 1e-4 ? 1.0 / 12 + t * t / 720 : 1 / (t * t) - (1 + std::cos(t)) / (2 * t * std::sin(t));
  return Eigen::Matrix3d::Identity() - 0.5 * W + c * W * W;
}

// D = ∂(Plus(x, δ) ⊟ x0)/∂δ at δ = 0, given delta = x ⊟ x0.
bool minus_derivative(const ceres::Manifold* m, const double* x, const double* x0, const Eigen::VectorXd& delta,
                      Eigen::MatrixXd& D) {
  const int t = static_cast<int>(delta.size());
  D.setIdentity(t, t);
  if (is_linear(m) || delta.isZero(0.0)) return true;
  if (dynamic_cast<const ceres::EigenQuaternionManifold*>(m) != nullptr ||
      dynamic_cast<const ceres::QuaternionManifold*>(m) != nullptr) {
    D = inverse_left_jacobian(2.0 * delta.head<3>());
    return true;
  }
  // Any other manifold: central differences; the step balances truncation against rounding.
  const double h = std::cbrt(std::numeric_limits<double>::epsilon());
  std::vector<double> moved(static_cast<std::size_t>(m->AmbientSize()));
  Eigen::VectorXd step(t), plus(t), minus(t);
  for (int k = 0; k < t; ++k) {
    step.setZero();
    step[k] = h;
    if (!m->Plus(x, step.data(), moved.data()) || !m->Minus(moved.data(), x0, plus.data())) return false;
    step[k] = -h;
    if (!m->Plus(x, step.data(), moved.data()) || !m->Minus(moved.data(), x0, minus.data())) return false;
    D.col(k) = (plus - minus) / (2 * h);
  }
  return true;
}

// The Jacobi-scaled eigen decomposition of a symmetric positive semi-definite A: with s = diag(A)^(-1/2) (0 where
// the diagonal vanishes), diag(s)·A·diag(s) ≈ V·diag(lambda)·Vᵀ over the eigenvalues above the floor.
struct ScaledEigen {
  Eigen::VectorXd s, lambda;
  Eigen::MatrixXd V;
};
ScaledEigen scaled_eigen(const Eigen::MatrixXd& A, const Eigen::VectorXd& diag, double floor) {
  ScaledEigen e;
  e.s = diag.unaryExpr([](double d) { return d > 0 ? 1 / std::sqrt(d) : 0.0; });
  const Eigen::MatrixXd S = e.s.asDiagonal() * A * e.s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
  const Eigen::VectorXd& l = eig.eigenvalues();  // ascending
  const double cut = l.size() > 0 ? floor * std::max(l[l.size() - 1], 0.0) : 0.0;
  Eigen::Index first = 0;
  while (first < l.size() && !(l[first] > cut && l[first] > 0)) ++first;
  e.lambda = l.tail(l.size() - first);
  e.V = eig.eigenvectors().rightCols(l.size() - first);
  return e;
}

// A diagonal entry that cancelled down to rounding level in a Schur complement lost all of its information.
Eigen::VectorXd cancelled(Eigen::VectorXd d, const Eigen::VectorXd& before) {
  for (Eigen::Index i = 0; i < d.size(); ++i)
    if (d[i] <= 1e3 * std::numeric_limits<double>::epsilon() * before[i]) d[i] = 0;
  return d;
}

// Schur-complements coordinates m of (H, b) onto coordinates r, in place: with H_mm⁺ = diag(s)·V·Λ⁻¹·Vᵀ·diag(s)
// and W = H_rm·diag(s)·V·Λ^(-1/2), H_rr -= W·Wᵀ and b_r -= W·Λ^(-1/2)·Vᵀ·diag(s)·b_m.
void eliminate(Eigen::MatrixXd& H, Eigen::VectorXd& b, const std::vector<int>& m, const std::vector<int>& r,
               const Eigen::VectorXd& diag0, double floor) {
  if (m.empty() || r.empty()) return;
  const Eigen::MatrixXd Hmm = H(m, m);
  const ScaledEigen e = scaled_eigen(Hmm, cancelled(Hmm.diagonal(), diag0(m)), floor);
  const Eigen::VectorXd inv_sqrt = e.lambda.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd W = H(r, m) * e.s.asDiagonal() * e.V * inv_sqrt.asDiagonal();
  const Eigen::VectorXd w = inv_sqrt.asDiagonal() * (e.V.transpose() * (e.s.asDiagonal() * b(m)));
  H(r, r) -= W * W.transpose();
  b(r) -= W * w;
}

}  // namespace

Marginalizer::Marginalizer(double relative_eigen_floor) : floor_(relative_eigen_floor) {
  if (!(floor_ >= 0 && floor_ < 1)) throw std::invalid_argument("Marginalizer: eigenvalue floor must be in [0, 1)");
}

void Marginalizer::add_block(MarginalBlock b) {
  if (b.values == nullptr || b.size <= 0) throw std::invalid_argument("Marginalizer: block without values or size");
  if (b.manifold != nullptr && b.manifold->AmbientSize() != b.size)
    throw std::invalid_argument("Marginalizer: block size differs from its manifold's ambient size");
  const auto [it, inserted] = index_.emplace(b.values, blocks_.size());
  if (inserted) {
    blocks_.push_back(b);
  } else if (blocks_[it->second].size != b.size || blocks_[it->second].manifold != b.manifold) {
    throw std::invalid_argument("Marginalizer: block declared twice with different size or manifold");
  }
}

void Marginalizer::add_residual(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                                std::vector<const double*> blocks, double weight) {
  if (cost == nullptr) throw std::invalid_argument("Marginalizer: residual without a cost function");
  if (!(weight > 0 && std::isfinite(weight))) throw std::invalid_argument("Marginalizer: weight must be > 0");
  residuals_.push_back({cost, loss, std::move(blocks), weight});
}

void Marginalizer::marginalize(const double* block) { marginalized_.insert(block); }

std::shared_ptr<MarginalPrior> Marginalizer::build() const {
  for (const double* m : marginalized_)
    if (index_.count(m) == 0) throw std::invalid_argument("Marginalizer: marginalized block was never declared");
  // Which residuals and blocks take part; tangent offsets put the marginalized blocks first.
  std::vector<std::size_t> used;
  std::vector<char> touched(blocks_.size(), 0);
  std::vector<std::set<std::size_t>> neighbours(blocks_.size());
  for (std::size_t i = 0; i < residuals_.size(); ++i) {
    const Residual& res = residuals_[i];
    const auto& sizes = res.cost->parameter_block_sizes();
    const auto refuse = [&](const char* what) {
      return std::invalid_argument("Marginalizer: residual #" + std::to_string(i) + " (" + type_name(*res.cost) +
                                   ") " + what);
    };
    if (sizes.size() != res.blocks.size()) throw refuse("has the wrong number of parameter blocks");
    bool hits = false;
    for (std::size_t j = 0; j < res.blocks.size(); ++j) {
      const auto it = index_.find(res.blocks[j]);
      if (it == index_.end() || blocks_[it->second].size != sizes[j])
        throw refuse("uses an undeclared block or one of the wrong size");
      hits = hits || marginalized_.count(res.blocks[j]) > 0;
    }
    if (!hits) continue;
    used.push_back(i);
    for (const double* b : res.blocks) {
      touched[index_.at(b)] = 1;
      for (const double* c : res.blocks)
        if (c != b) neighbours[index_.at(b)].insert(index_.at(c));
    }
  }
  std::vector<int> offset(blocks_.size(), -1);
  int n = 0, n_m = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      if (!touched[i] || (marginalized_.count(blocks_[i].values) > 0) != (pass == 0)) continue;
      offset[i] = n;
      n += tangent_size(blocks_[i].size, blocks_[i].manifold);
    }
    if (pass == 0) n_m = n;
  }
  const int n_k = n - n_m;
  if (n_k == 0) return nullptr;

  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  for (const std::size_t i : used) accumulate(i, offset, H, b);

  // Marginalized blocks sharing no residual with one another (landmarks, typically) make H_mm block-diagonal:
  // each is eliminated alone onto its neighbours, in O(neighbours²); the rest go together. For a positive
  // semi-definite H the generalized Schur complement obeys the quotient rule, so the order changes nothing.
  const Eigen::VectorXd diag0 = H.diagonal();
  const auto coords = [&](std::size_t i, std::vector<int>& out) {
    for (int c = 0; c < tangent_size(blocks_[i].size, blocks_[i].manifold); ++c) out.push_back(offset[i] + c);
  };
  std::vector<std::size_t> order;
  std::vector<int> degree(blocks_.size(), 0);
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    if (!touched[i] || marginalized_.count(blocks_[i].values) == 0) continue;
    order.push_back(i);
    for (const std::size_t j : neighbours[i]) degree[i] += marginalized_.count(blocks_[j].values) > 0;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return degree[x] < degree[y]; });
  std::vector<char> alone(blocks_.size(), 0);
  std::vector<int> rest, kept_coords(static_cast<std::size_t>(n_k));
  std::iota(kept_coords.begin(), kept_coords.end(), n_m);
  for (const std::size_t i : order) {
    alone[i] = std::none_of(neighbours[i].begin(), neighbours[i].end(), [&](std::size_t j) { return alone[j]; });
    if (!alone[i]) {
      coords(i, rest);
      continue;
    }
    std::vector<int> m, r;
    coords(i, m);
    for (const std::size_t j : neighbours[i]) coords(j, r);
    eliminate(H, b, m, r, diag0, floor_);
  }
  eliminate(H, b, rest, kept_coords, diag0, floor_);
  Eigen::MatrixXd Hs = H.bottomRightCorner(n_k, n_k);
  Hs = 0.5 * (Hs + Hs.transpose()).eval();
  const Eigen::VectorXd bs = b.tail(n_k);

  // H* = J*ᵀ J* with J* = Λ^(1/2)·Vᵀ·diag(s)⁻¹, and r* = Λ^(-1/2)·Vᵀ·diag(s)·b*, so J*ᵀ r* is b* projected on the
  // range of H* (where b* lies).
  const ScaledEigen e = scaled_eigen(Hs, cancelled(Hs.diagonal(), diag0.tail(n_k)), floor_);
  if (e.lambda.size() == 0) return nullptr;
  const Eigen::VectorXd unscale = e.s.unaryExpr([](double s) { return s > 0 ? 1 / s : 0.0; });
  Eigen::MatrixXd J = e.lambda.cwiseSqrt().asDiagonal() * e.V.transpose() * unscale.asDiagonal();
  Eigen::VectorXd r = e.lambda.cwiseSqrt().cwiseInverse().asDiagonal() * (e.V.transpose() * (e.s.asDiagonal() * bs));

  std::vector<MarginalPrior::Kept> kept;
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    if (offset[i] < n_m) continue;
    const MarginalBlock& blk = blocks_[i];
    kept.push_back({blk.values, blk.manifold, std::vector<double>(blk.values, blk.values + blk.size),
                    tangent_size(blk.size, blk.manifold)});
  }
  return std::make_shared<MarginalPrior>(std::move(kept), std::move(J), std::move(r));
}

// Adds residual i's Jᵀ J and Jᵀ r, in the tangent spaces and with the loss applied as Ceres applies it.
void Marginalizer::accumulate(std::size_t i, const std::vector<int>& offset, Eigen::MatrixXd& H,
                              Eigen::VectorXd& b) const {
  const Residual& res = residuals_[i];
  const auto fail = [&](const std::string& what) {
    return std::runtime_error("Marginalizer: residual #" + std::to_string(i) + " (" + type_name(*res.cost) + ") " +
                              what + " at the linearization point");
  };
  const int nr = res.cost->num_residuals();
  const std::size_t nb = res.blocks.size();
  Eigen::VectorXd r(nr);
  std::vector<RowMajor> Ja(nb);
  std::vector<double*> jptr(nb);
  for (std::size_t j = 0; j < nb; ++j) {
    Ja[j].setZero(nr, blocks_[index_.at(res.blocks[j])].size);
    jptr[j] = Ja[j].data();
  }
  if (!res.cost->Evaluate(res.blocks.data(), r.data(), jptr.data())) throw fail("failed to evaluate");
  if (!r.allFinite()) throw fail("gave non-finite residuals");
  std::vector<Eigen::MatrixXd> Jt(nb);
  std::vector<int> at(nb);
  for (std::size_t j = 0; j < nb; ++j) {
    const MarginalBlock& blk = blocks_[index_.at(res.blocks[j])];
    if (!Ja[j].allFinite()) throw fail("gave a non-finite Jacobian");
    at[j] = offset[index_.at(res.blocks[j])];
    if (blk.manifold == nullptr) {
      Jt[j] = Ja[j];
      continue;
    }
    RowMajor P(blk.size, blk.manifold->TangentSize());
    if (!blk.manifold->PlusJacobian(blk.values, P.data())) throw fail("block's PlusJacobian failed");
    Jt[j] = Ja[j] * P;
  }
  // Robust correction: r ← sqrt(w·ρ')/(1-α)·r, J ← sqrt(w·ρ')·(I - α/‖r‖²·r·rᵀ)·J, α = 1 - sqrt(1 + 2‖r‖²ρ''/ρ')
  // where ρ'' > 0, else α = 0 (Ceres' choice: the square root is then always real).
  const double sq = r.squaredNorm();
  double rho[3] = {sq, 1.0, 0.0};
  if (res.loss != nullptr) res.loss->Evaluate(sq, rho);
  const double rho1 = res.weight * rho[1], rho2 = res.weight * rho[2];
  if (!(rho1 >= 0) || !std::isfinite(rho1) || !std::isfinite(rho2)) throw fail("has a loss with invalid derivatives");
  const double sqrt_rho1 = std::sqrt(rho1);
  double r_scale = sqrt_rho1, alpha_sq = 0;
  if (sq > 0 && rho2 > 0 && rho1 > 0) {
    const double alpha = 1 - std::sqrt(1 + 2 * sq * rho2 / rho1);
    r_scale = sqrt_rho1 / (1 - alpha);
    alpha_sq = alpha / sq;
  }
  int width = 0;
  for (const auto& Jj : Jt) width += static_cast<int>(Jj.cols());
  Eigen::MatrixXd Jr(nr, width);  // one product for the whole residual, scattered to the blocks below
  for (std::size_t j = 0, c = 0; j < nb; c += static_cast<std::size_t>(Jt[j].cols()), ++j)
    Jr.middleCols(static_cast<Eigen::Index>(c), Jt[j].cols()) = Jt[j];
  if (alpha_sq != 0) Jr -= alpha_sq * r * (r.transpose() * Jr);
  Jr *= sqrt_rho1;
  r *= r_scale;
  const Eigen::MatrixXd G = Jr.transpose() * Jr;
  const Eigen::VectorXd g = Jr.transpose() * r;
  for (std::size_t j = 0, cj = 0; j < nb; cj += static_cast<std::size_t>(Jt[j].cols()), ++j) {
    const Eigen::Index tj = Jt[j].cols(), oj = static_cast<Eigen::Index>(cj);
    b.segment(at[j], tj) += g.segment(oj, tj);
    for (std::size_t k = 0, ck = 0; k < nb; ck += static_cast<std::size_t>(Jt[k].cols()), ++k)
      H.block(at[j], at[k], tj, Jt[k].cols()) += G.block(oj, static_cast<Eigen::Index>(ck), tj, Jt[k].cols());
  }
}

MarginalPrior::MarginalPrior(std::vector<Kept> kept, Eigen::MatrixXd J, Eigen::VectorXd r)
    : kept_(std::move(kept)), J_(std::move(J)), r_(std::move(r)) {
  int n = 0;
  for (const Kept& k : kept_) {
    pointers_.push_back(k.block);
    offsets_.push_back(n);
    n += k.tangent_size;
    mutable_parameter_block_sizes()->push_back(static_cast<int32_t>(k.x0.size()));
  }
  if (J_.cols() != n || J_.rows() != r_.size() || r_.size() == 0)
    throw std::invalid_argument("MarginalPrior: Jacobian and residual do not match the kept blocks");
  set_num_residuals(static_cast<int>(r_.size()));
}

bool MarginalPrior::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  Eigen::VectorXd dx(J_.cols());
  for (std::size_t i = 0; i < kept_.size(); ++i) {
    const Kept& k = kept_[i];
    auto d = dx.segment(offsets_[i], k.tangent_size);
    if (k.manifold == nullptr) {
      d = Eigen::Map<const Eigen::VectorXd>(parameters[i], k.tangent_size) -
          Eigen::Map<const Eigen::VectorXd>(k.x0.data(), k.tangent_size);
    } else if (!k.manifold->Minus(parameters[i], k.x0.data(), d.data())) {
      return false;
    }
  }
  Eigen::Map<Eigen::VectorXd>(residuals, r_.size()) = r_ + J_ * dx;
  if (jacobians == nullptr) return true;
  for (std::size_t i = 0; i < kept_.size(); ++i) {
    if (jacobians[i] == nullptr) continue;
    const Kept& k = kept_[i];
    const int ambient = static_cast<int>(k.x0.size());
    Eigen::Map<RowMajor> Ji(jacobians[i], J_.rows(), ambient);
    const auto cols = J_.middleCols(offsets_[i], k.tangent_size);
    if (k.manifold == nullptr) {
      Ji = cols;
      continue;
    }
    Eigen::MatrixXd D;
    RowMajor M(k.tangent_size, ambient);
    if (!minus_derivative(k.manifold, parameters[i], k.x0.data(), dx.segment(offsets_[i], k.tangent_size), D) ||
        !k.manifold->MinusJacobian(parameters[i], M.data()))
      return false;
    Ji = cols * D * M;
  }
  return true;
}

}  // namespace lvio
