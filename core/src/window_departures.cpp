// What the local window leaves behind as it slides: the factors no local solve can reach again are freed, and each
// keyframe that left becomes a relative-pose constraint for the keyframe pose graph.
#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include <Eigen/Eigenvalues>

#include "factor_graph_impl.hpp"

namespace lvio {

Eigen::Matrix<double, 6, 6> default_departure_information() {
  constexpr double kSigmaRotation = 0.05, kSigmaPosition = 0.5;  // rad, m
  Eigen::Matrix<double, 6, 1> d;  // e's order: position, rotation
  d << Eigen::Vector3d::Constant(1 / (kSigmaPosition * kSigmaPosition)),
      Eigen::Vector3d::Constant(1 / (kSigmaRotation * kSigmaRotation));
  return d.asDiagonal();
}

std::optional<Eigen::Matrix<double, 6, 6>> relative_information(ceres::Problem& problem,
                                                                const std::vector<ceres::ResidualBlockId>& factors,
                                                                const SolveBlocks& blocks, KeyframeId id,
                                                                const Eigen::Quaterniond& R_predecessor) {
  auto rot = blocks.find(VariableRef::keyframe(id, StateBlock::Rotation));
  auto pos = blocks.find(VariableRef::keyframe(id, StateBlock::Position));
  if (factors.empty() || rot == blocks.end() || pos == blocks.end() || rot->second.constant || pos->second.constant)
    return std::nullopt;
  // The Gauss-Newton block of the keyframe's own factors at the solution, everything else held at its estimate.
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = {rot->second.data, pos->second.data};
  options.residual_blocks = factors;
  options.apply_loss_function = true;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(options, nullptr, nullptr, nullptr, &crs)) return std::nullopt;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row)
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) J(row, crs.cols[k]) = crs.values[k];
  if (J.cols() != 6) return std::nullopt;
  // Ceres' quaternion tangent δ perturbs on the left in the world frame, q ← [cos|δ|, sin|δ|·δ/|δ|]·q: a rotation by
  // φ = 2δ, so ∂r/∂φ = ½·∂r/∂δ. Then e = A·[φ; δp] with A = [0, R_aᵀ; R_bᵀ, 0] orthogonal, so Λ_e = A·Λ·Aᵀ.
  J.leftCols<3>() *= 0.5;
  const Eigen::Matrix<double, 6, 6> world = J.transpose() * J;
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  A.topRightCorner<3, 3>() = R_predecessor.normalized().toRotationMatrix().transpose();
  A.bottomLeftCorner<3, 3>() = Eigen::Quaterniond(rot->second.data).normalized().toRotationMatrix().transpose();
  Eigen::Matrix<double, 6, 6> information = A * world * A.transpose();
  information = 0.5 * (information + information.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(information);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0) || !information.allFinite())
    return std::nullopt;  // a direction the keyframe's own factors leave open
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
    for (const Indexed& f : owner->second)
      if (behind_window(*f.entry)) dead.push_back(f.id);
    erase_factors(dead, true);
  }
  return departures;
}

}  // namespace lvio
