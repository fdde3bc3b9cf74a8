// graph.old_keyframes: marginalize. When keyframes leave the window, the factors on them whose family allows it
// (and the priors from earlier slides) are linearized at the current estimate and folded, by the Schur
// complement, into one linear prior on the blocks they also touch (lvio/marginalization.hpp). Blocks held
// constant (the anchored first pose, keyframes already behind the window) are bound to their values, so the prior
// never reaches back into the past. Factors of families that do not marginalize (landmark observations) stay, with
// the leaving keyframe held fixed, as in graph.old_keyframes: fix.
#include <Eigen/Geometry>
#include <Eigen/QR>

#include "factor_graph_impl.hpp"
#include "lvio/marginalization.hpp"

namespace lvio {
namespace {

// A cost function with some parameter blocks bound to fixed values; the others, in order, are its blocks.
class BoundCost final : public ceres::CostFunction {
 public:
  // bound[i]: the value of block i, or nullptr when block i stays a parameter.
  BoundCost(const ceres::CostFunction& inner, std::vector<const double*> bound)
      : inner_(inner), bound_(std::move(bound)) {
    set_num_residuals(inner.num_residuals());
    for (std::size_t i = 0; i < bound_.size(); ++i)
      if (!bound_[i]) mutable_parameter_block_sizes()->push_back(inner.parameter_block_sizes()[i]);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    std::vector<const double*> all(bound_.size());
    std::vector<double*> jac(bound_.size(), nullptr);
    std::size_t k = 0;
    for (std::size_t i = 0; i < bound_.size(); ++i) {
      if (bound_[i]) {
        all[i] = bound_[i];
        continue;
      }
      all[i] = parameters[k];
      if (jacobians) jac[i] = jacobians[k];
      ++k;
    }
    return inner_.Evaluate(all.data(), residuals, jacobians ? jac.data() : nullptr);
  }

 private:
  const ceres::CostFunction& inner_;
  std::vector<const double*> bound_;
};

}  // namespace

const char* const kMarginalPriorFamily = "marginal_prior";

bool FactorGraph::Impl::held_constant(const VariableRef& r, bool anchor_first) const {
  if (r.kind == VariableRef::Kind::Variable) return variables.at(r.id).constant;
  if (r.id < retired_below) return true;
  if (keyframes.at(r.id).constant.count(r.block)) return true;
  return anchor_first && r.id == first_keyframe && (r.block == StateBlock::Rotation || r.block == StateBlock::Position);
}

void FactorGraph::Impl::marginalize_before(KeyframeId oldest_free, bool anchor_first) {
  if (oldest_free <= retired_below) return;
  std::set<FactorId> used;
  for (auto kf = keyframes.lower_bound(retired_below); kf != keyframes.end() && kf->first < oldest_free; ++kf) {
    auto owner = factors_of.find({VariableRef::Kind::Keyframe, kf->first});
    if (owner == factors_of.end()) continue;
    for (const auto& [id, f] : owner->second) {
      const FamilyOptions& o = families.at(f->family);
      if (priors.count(id) || (o.marginalize && o.in_local && o.weight > 0)) used.insert(id);
    }
  }
  if (used.empty()) return;

  // The linearization point: copies of the current estimates, at stable addresses.
  std::map<VariableRef, std::vector<double>> values;
  std::map<const double*, VariableRef> ref_of;
  auto value_of = [&](const VariableRef& r) -> std::vector<double>& {
    auto [it, fresh] = values.try_emplace(r);
    if (fresh) {
      if (r.kind == VariableRef::Kind::Keyframe) {
        const auto& v = keyframes.at(r.id).values;
        const int off = state_block_offset(r.block);
        it->second.assign(v.begin() + off, v.begin() + off + state_block_size(r.block));
      } else {
        it->second = variables.at(r.id).values;
      }
      ref_of.emplace(it->second.data(), r);
    }
    return it->second;
  };
  Marginalizer m;
  std::vector<FactorId> consumed;  // the factors the prior takes over: those touching a marginalized block
  std::vector<std::unique_ptr<BoundCost>> bound;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  for (FactorId id : used) {
    const FactorEntry& f = factors.at(id);
    std::vector<const double*> fixed, free;
    bool marginalized = false;
    for (const VariableRef& r : f.refs) {
      const std::vector<double>& v = value_of(r);
      if (held_constant(r, anchor_first)) {
        fixed.push_back(v.data());
        continue;
      }
      fixed.push_back(nullptr);
      free.push_back(v.data());
      const ceres::Manifold* manifold = r.kind == VariableRef::Kind::Keyframe
                                            ? (r.block == StateBlock::Rotation ? quaternion.get() : nullptr)
                                            : variables.at(r.id).manifold.get();
      m.add_block({v.data(), static_cast<int>(v.size()), manifold});
      if (r.kind == VariableRef::Kind::Keyframe && r.id < oldest_free) {
        m.marginalize(v.data());
        marginalized = true;
      }
    }
    if (!marginalized) continue;
    consumed.push_back(id);
    bound.push_back(std::make_unique<BoundCost>(*f.cost, fixed));
    losses.push_back(priors.count(id) ? nullptr : family_loss(families.at(f.family)));
    m.add_residual(bound.back().get(), losses.back().get(), free);
  }
  std::shared_ptr<MarginalPrior> prior;
  try {
    prior = m.build();
  } catch (const std::exception& e) {
    // A factor that cannot be linearized here leaves the window as in graph.old_keyframes: fix.
    marginalization_failures.push_back(e.what());
    return;
  }
  erase_factors(consumed);
  for (FactorId id : consumed) priors.erase(id);
  if (!prior) return;
  std::vector<VariableRef> refs;
  for (const double* block : prior->kept_blocks()) refs.push_back(ref_of.at(block));
  const FactorId id = ids->factor++;
  insert_factor(id, FactorEntry{kMarginalPriorFamily, prior, refs});
  priors.insert(id);
}

void FactorGraph::Impl::drop_priors_touching(const VariableRef& r) {
  auto owner = factors_of.find({r.kind, r.id});
  if (owner == factors_of.end()) return;
  std::vector<FactorId> gone;
  for (const auto& [id, f] : owner->second) {
    if (!priors.count(id)) continue;
    const auto& refs = f->refs;
    if (std::find(refs.begin(), refs.end(), r) != refs.end()) gone.push_back(id);
  }
  for (FactorId id : gone) {
    erase_factor(id);
    priors.erase(id);
  }
}

// A keyframe moved by T ↦ C·T keeps its prior if the prior moves with it: its linearization point moves by C, and
// the columns of its world-frame rotation, position and velocity tangents turn by R_C⁻¹, so r(C·x) is what r(x)
// was. A world direction d ↦ R·d does the same in its manifold's tangent: a step δ at d0 is the step M·δ at R·d0,
// with M = P(R·d0)⁺·R·P(d0) (P: the manifold's Plus Jacobian at zero), so its columns take M⁻¹.
void FactorGraph::Impl::move_priors(const std::map<KeyframeId, Eigen::Isometry3d>& corrections,
                                    const std::optional<Eigen::Matrix3d>& world_rotation) {
  for (FactorId id : priors) {
    FactorEntry& f = factors.at(id);
    const auto& old = static_cast<const MarginalPrior&>(*f.cost);
    Eigen::MatrixXd J = old.jacobian();
    std::vector<MarginalPrior::Kept> kept;
    int col = 0;
    for (std::size_t i = 0; i < f.refs.size(); ++i) {
      const VariableRef& r = f.refs[i];
      MarginalPrior::Kept k{old.kept_blocks()[i], old.manifold(i), old.linearization_point(i), 0};
      k.tangent_size = k.manifold ? k.manifold->TangentSize() : static_cast<int>(k.x0.size());
      auto c = r.kind == VariableRef::Kind::Keyframe ? corrections.find(r.id) : corrections.end();
      if (c != corrections.end() && r.block != StateBlock::AccelBias && r.block != StateBlock::GyroBias) {
        const Eigen::Matrix3d R = c->second.linear();
        if (r.block == StateBlock::Rotation) {
          Eigen::Map<Eigen::Quaterniond> q(k.x0.data());
          q = (Eigen::Quaterniond(R) * q).normalized();
        } else {
          Eigen::Map<Eigen::Vector3d> v(k.x0.data());
          v = R * v;
          if (r.block == StateBlock::Position) v += c->second.translation();
        }
        J.middleCols<3>(col) = J.middleCols<3>(col) * R.transpose();
      } else if (world_rotation && r.kind == VariableRef::Kind::Variable && variables.count(r.id) &&
                 variables.at(r.id).frame == WorldFrame::Direction) {
        const Eigen::Vector3d d0(k.x0.data()), d1 = *world_rotation * d0;
        Eigen::MatrixXd M = *world_rotation;
        if (k.manifold) {
          Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> P0(3, k.tangent_size),
              P1(3, k.tangent_size);
          k.manifold->PlusJacobian(d0.data(), P0.data());
          k.manifold->PlusJacobian(d1.data(), P1.data());
          M = P1.completeOrthogonalDecomposition().pseudoInverse() * *world_rotation * P0;
        }
        J.middleCols(col, k.tangent_size) = J.middleCols(col, k.tangent_size) * M.inverse();
        Eigen::Map<Eigen::Vector3d>(k.x0.data()) = d1;
      }
      col += k.tangent_size;
      kept.push_back(std::move(k));
    }
    f.cost = std::make_shared<MarginalPrior>(std::move(kept), std::move(J), old.residual());
  }
}

}  // namespace lvio
