// Keeping the visual part of the graph bounded and the local map in step with the solver.
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "stereo_odometry.hpp"

namespace lvio::stereo {

void StereoOdometry::remove_landmark(LandmarkId id, Transaction& tx) {
  // Removing the variable drops its factors too (the graph indexes factors by what they touch).
  if (const Landmark* l = map_.find(id); l && l->variable != 0) tx.remove_variable(l->variable);
  map_.erase(id);
  ctx_.diagnostics().count("landmarks_removed");
}

void StereoOdometry::drop_dead_tracks() {
  std::vector<Track> kept;
  for (const Track& tr : tracks_)
    if (map_.find(tr.landmark)) kept.push_back(tr);
  tracks_ = std::move(kept);
}

void StereoOdometry::prune(Transaction& tx) {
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
  for (LandmarkId id : gone) remove_landmark(id, tx);
}

void StereoOdometry::refresh_from(const GraphSnapshot& solved, Transaction& tx) {
  std::vector<LandmarkId> gone;
  const double min_inverse_depth = 1.0 / (2 * stereo_.max_depth());
  for (auto& [id, l] : map_.all()) {
    const KeyframeState* host = solved.keyframe(l.host);
    if (!host) continue;  // not in this solve: unchanged
    // Seen by its host alone, a landmark is not in the graph; it moves with its host.
    if (const std::vector<double>* value = l.variable != 0 ? solved.variable(l.variable) : nullptr) {
      // A landmark the solver pushed behind the camera or to infinity has lost its depth information.
      if ((*value)[0] < min_inverse_depth) {
        gone.push_back(id);
        continue;
      }
      l.inverse_depth = (*value)[0];
    }
    l.world = LandmarkMap::world_point(l, host->pose(), rig_.T_body_left);
  }
  for (LandmarkId id : gone) remove_landmark(id, tx);
  // The frames since were tracked against the keyframes' old estimates, as the landmarks were: both move now.
  history_.follow(solved);
  if (!keyframes_.empty())
    if (const KeyframeState* newest = solved.keyframe(keyframes_.back())) last_keyframe_pose_ = newest->pose();
}

// Judged on the costs the solve left (½‖r‖², r in units of sigma_px); a factor the solve did not include (added
// while it ran) waits for the next one.
void StereoOdometry::reject_outliers(const GraphSnapshot& solved, Transaction& tx) {
  const std::unordered_set<KeyframeId> window(keyframes_.begin(), keyframes_.end());
  const KeyframeId newest = keyframes_.empty() ? 0 : keyframes_.back();
  const double max_r2 = (o_.max_residual_px / o_.sigma_px) * (o_.max_residual_px / o_.sigma_px);
  std::vector<LandmarkId> gone;
  std::unordered_set<LandmarkId> untrack;
  for (auto& [id, l] : map_.all()) {
    // A lidar depth the solve could not reconcile with the views (a return from behind the feature's corner, a
    // thin pole) goes; the landmark stays.
    if (l.depth_factor != 0 && window.count(l.host))
      if (const auto cost = solved.cost(l.depth_factor); cost && 2 * *cost > max_r2) {
        ctx_.diagnostics().count("lidar_depths_rejected");
        tx.remove_factor(std::exchange(l.depth_factor, 0));
      }
    for (auto it = l.observations.begin(); it != l.observations.end();) {
      const std::optional<double> cost = window.count(it->keyframe) ? solved.cost(it->factor) : std::nullopt;
      if (!cost || 2 * *cost <= max_r2) {
        ++it;
        continue;
      }
      ctx_.diagnostics().count("observations_rejected");
      if (it->host_stereo) {  // the depth itself is wrong: the whole landmark goes
        gone.push_back(id);
        break;
      }
      if (it->keyframe == newest) untrack.insert(id);
      tx.remove_factor(it->factor);
      it = l.observations.erase(it);
    }
  }
  for (LandmarkId id : gone) remove_landmark(id, tx);
  if (!untrack.empty()) {
    std::vector<Track> kept;
    for (const Track& tr : tracks_)
      if (!untrack.count(tr.landmark)) kept.push_back(tr);
    tracks_ = std::move(kept);
  }
  drop_dead_tracks();
}

void StereoOdometry::on_optimized(const GraphSnapshot& solved) {
  ScopedTimer t(ctx_.diagnostics(), "after_solve");
  Transaction tx = ctx_.transaction();
  refresh_from(solved, tx);
  reject_outliers(solved, tx);
  ctx_.submit(tx);
}

}  // namespace lvio::stereo
