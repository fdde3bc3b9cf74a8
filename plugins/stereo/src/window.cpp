// Keeping the visual part of the graph bounded and the local map in step with the solver.
#include <unordered_map>
#include <unordered_set>

#include "stereo_odometry.hpp"

namespace lvio::stereo {

void StereoOdometry::remove_landmark(LandmarkId id) {
  // Removing the variable drops its factors too (the graph indexes factors by what they touch).
  if (const Landmark* l = map_.find(id)) ctx_.graph().remove_variable(l->variable);
  map_.erase(id);
  ctx_.diagnostics().count("landmarks_removed");
}

void StereoOdometry::drop_dead_tracks() {
  std::vector<Track> kept;
  for (const Track& tr : tracks_)
    if (map_.find(tr.landmark)) kept.push_back(tr);
  tracks_ = std::move(kept);
}

void StereoOdometry::prune() {
  const auto window = static_cast<std::size_t>(std::max(1, ctx_.graph().settings().window_size));
  while (keyframes_.size() > window) keyframes_.pop_front();
  if (keyframes_.size() < window) return;
  // A landmark no keyframe of the window sees, and that KLT has lost, can no longer gain an observation; its
  // factors would only pin fixed keyframes, so it leaves the graph. Landmarks still tracked stay, whatever their
  // host's age: the graph holds that host fixed.
  const KeyframeId oldest = keyframes_.front();
  std::unordered_set<LandmarkId> tracked;
  for (const Track& tr : tracks_) tracked.insert(tr.landmark);
  std::vector<LandmarkId> gone;
  for (const auto& [id, l] : map_.all())
    if (!tracked.count(id) && l.last_keyframe < oldest) gone.push_back(id);
  for (LandmarkId id : gone) remove_landmark(id);
}

void StereoOdometry::refresh_from_graph() {
  auto& g = ctx_.graph();
  std::unordered_map<KeyframeId, Eigen::Isometry3d> poses;
  auto pose_of = [&](KeyframeId id) -> const Eigen::Isometry3d* {
    auto it = poses.find(id);
    if (it == poses.end()) {
      const auto kf = g.keyframe(id);
      if (!kf) return nullptr;
      it = poses.emplace(id, kf->pose()).first;
    }
    return &it->second;
  };
  std::vector<LandmarkId> gone;
  const double min_inverse_depth = 1.0 / (2 * stereo_.max_depth());
  for (auto& [id, l] : map_.all()) {
    const auto value = g.variable_value(l.variable);
    const Eigen::Isometry3d* host = pose_of(l.host);
    // A landmark the solver pushed behind the camera or to infinity has lost its depth information.
    if (!value || !host || (*value)[0] < min_inverse_depth) {
      gone.push_back(id);
      continue;
    }
    l.inverse_depth = (*value)[0];
    l.world = LandmarkMap::world_point(l, *host, rig_.T_body_left);
  }
  for (LandmarkId id : gone) remove_landmark(id);
  // Frames since the newest keyframe were tracked against its old estimate; move them with it so the constant
  // velocity prediction does not see a jump.
  if (!keyframes_.empty()) {
    if (const Eigen::Isometry3d* newest = pose_of(keyframes_.back())) {
      const Eigen::Isometry3d correction = *newest * last_keyframe_pose_.inverse();
      for (FramePose& f : frames_) f.T_world_body = correction * f.T_world_body;
      last_keyframe_pose_ = *newest;
    }
  }
}

void StereoOdometry::reject_outliers() {
  auto& g = ctx_.graph();
  std::unordered_map<KeyframeId, KeyframeState> states;
  auto state_of = [&](KeyframeId id) -> const KeyframeState* {
    auto it = states.find(id);
    if (it == states.end()) {
      const auto kf = g.keyframe(id);
      if (!kf) return nullptr;
      it = states.emplace(id, *kf).first;
    }
    return &it->second;
  };
  const std::unordered_set<KeyframeId> window(keyframes_.begin(), keyframes_.end());
  const KeyframeId newest = keyframes_.empty() ? 0 : keyframes_.back();
  const double max_r2 = (o_.max_residual_px / o_.sigma_px) * (o_.max_residual_px / o_.sigma_px);
  std::vector<LandmarkId> gone;
  std::unordered_set<LandmarkId> untrack;
  for (auto& [id, l] : map_.all()) {
    const KeyframeState* host = state_of(l.host);
    if (!host) continue;
    const double q_h[4] = {host->rotation.x(), host->rotation.y(), host->rotation.z(), host->rotation.w()};
    const double rho = l.inverse_depth;
    for (auto it = l.observations.begin(); it != l.observations.end();) {
      if (!window.count(it->keyframe)) {
        ++it;
        continue;
      }
      double r[2] = {0, 0};
      bool ok = false;
      if (it->host_stereo) {
        const double* params[] = {&rho};
        ok = it->cost->Evaluate(params, r, nullptr);
      } else if (const KeyframeState* target = state_of(it->keyframe)) {
        const double q_t[4] = {target->rotation.x(), target->rotation.y(), target->rotation.z(),
                               target->rotation.w()};
        const double* params[] = {q_h, host->position.data(), q_t, target->position.data(), &rho};
        ok = it->cost->Evaluate(params, r, nullptr);
      }
      if (ok && r[0] * r[0] + r[1] * r[1] <= max_r2) {
        ++it;
        continue;
      }
      ctx_.diagnostics().count("observations_rejected");
      if (it->host_stereo) {  // the depth itself is wrong: the whole landmark goes
        gone.push_back(id);
        break;
      }
      if (it->keyframe == newest) untrack.insert(id);
      g.remove_factor(it->factor);
      it = l.observations.erase(it);
    }
  }
  for (LandmarkId id : gone) remove_landmark(id);
  if (!untrack.empty()) {
    std::vector<Track> kept;
    for (const Track& tr : tracks_)
      if (!untrack.count(tr.landmark)) kept.push_back(tr);
    tracks_ = std::move(kept);
  }
  drop_dead_tracks();
}

void StereoOdometry::on_optimized() {
  ScopedTimer t(ctx_.diagnostics(), "after_solve");
  refresh_from_graph();
  reject_outliers();
}

}  // namespace lvio::stereo
