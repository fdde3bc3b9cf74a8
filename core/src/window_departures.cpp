// What the local window leaves behind as it slides: the factors no local solve can reach again are freed, and each
// keyframe that left becomes a relative-pose constraint for the keyframe pose graph.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "factor_graph_impl.hpp"

namespace lvio {

Eigen::Matrix<double, 6, 6> default_departure_information() {
  constexpr double kSigmaRotation = 0.05, kSigmaPosition = 0.5;  // rad, m
  Eigen::Matrix<double, 6, 1> d;
  d << Eigen::Vector3d::Constant(1 / (kSigmaRotation * kSigmaRotation)),
      Eigen::Vector3d::Constant(1 / (kSigmaPosition * kSigmaPosition));
  return d.asDiagonal();
}

std::optional<Eigen::Matrix<double, 6, 6>> relative_information(ceres::Problem& problem, const SolveBlocks& blocks,
                                                                KeyframeId id, const Eigen::Quaterniond& R_predecessor) {
  auto rot = blocks.find(VariableRef::keyframe(id, StateBlock::Rotation));
  auto pos = blocks.find(VariableRef::keyframe(id, StateBlock::Position));
  if (rot == blocks.end() || pos == blocks.end() || rot->second.constant || pos->second.constant) return std::nullopt;
  const double* q = rot->second.data;
  const double* p = pos->second.data;
  ceres::Covariance::Options options;
  options.num_threads = 1;
  ceres::Covariance covariance(options);
  const std::vector<const double*> both{q, p};
  if (!covariance.Compute(both, &problem)) return std::nullopt;
  // Tangent order [φ, δp]: Ceres' quaternion manifold perturbs on the left, R ← Exp(φ)·R, in the world frame.
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> world;
  if (!covariance.GetCovarianceMatrixInTangentSpace(both, world.data())) return std::nullopt;
  // The predecessor a is fixed, so at the estimate e = [R_aᵀ·δp; R_bᵀ·φ] (lvio/relative_pose_factor.hpp).
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  A.topRightCorner<3, 3>() = R_predecessor.normalized().toRotationMatrix().transpose();
  A.bottomLeftCorner<3, 3>() = Eigen::Quaterniond(q).normalized().toRotationMatrix().transpose();
  Eigen::Matrix<double, 6, 6> relative = A * world * A.transpose();
  relative = 0.5 * (relative + relative.transpose());
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(relative);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.vectorD().minCoeff() > 0)) return std::nullopt;
  Eigen::Matrix<double, 6, 6> information = ldlt.solve(Eigen::Matrix<double, 6, 6>::Identity());
  information = 0.5 * (information + information.transpose());
  if (!information.allFinite()) return std::nullopt;
  return information;
}

std::vector<WindowDeparture> FactorGraph::Impl::retire_before(KeyframeId oldest_free) {
  std::vector<WindowDeparture> departures;
  if (oldest_free <= retired_below) return departures;
  const KeyframeId from = retired_below;
  retired_below = oldest_free;
  for (auto kf = keyframes.lower_bound(from); kf != keyframes.end() && kf->first < oldest_free; ++kf) {
    if (kf != keyframes.begin()) {
      const auto& prev = *std::prev(kf);
      KeyframeState a = prev.second.meta, b = kf->second.meta;
      unpack_state(prev.second.values, a);
      unpack_state(kf->second.values, b);
      WindowDeparture d;
      d.from = prev.first;
      d.to = kf->first;
      d.to_stamp = b.stamp;
      d.T_from_to = a.pose().inverse() * b.pose();
      auto info = window_information.find(kf->first);
      d.information_from_window = info != window_information.end();
      d.information = d.information_from_window ? info->second : default_departure_information();
      departures.push_back(d);
    }
    window_information.erase(kf->first);
    auto owner = factors_of.find({VariableRef::Kind::Keyframe, kf->first});
    if (owner == factors_of.end()) continue;
    std::vector<FactorId> dead;
    for (FactorId f : owner->second)
      if (behind_window(factors.at(f))) dead.push_back(f);
    for (FactorId f : dead) erase_factor(f, true);
  }
  return departures;
}

}  // namespace lvio
