// Relocalization after a restart: when a predictor (the IMU) carried the pose through the outage, the map is still
// in its frame, only the pose is uncertain by what the predictor drifted. The new keyframe's features are matched
// to the map's landmarks around their projection into the predicted pose, as wide as that drift can make it, and
// PnP on those matches gives the pose; a second, narrow matching from that pose re-associates the landmarks the
// wide one missed (near ones, whose projection moved most).
#include "stereo_odometry.hpp"

namespace lvio::stereo {

std::optional<StereoOdometry::Relocalized> StereoOdometry::relocalize(const Features& f,
                                                                       const Eigen::Isometry3d& T_world_body_pred) {
  ScopedTimer t(ctx_.diagnostics(), "relocalize");
  // PnP on keypoint-to-landmark matches, accepted with more inliers than tracking needs.
  const auto solve = [&](const MapMatches& matches, const Eigen::Isometry3d& T_guess) -> std::optional<PnpResult> {
    std::vector<Track> seen;
    for (const auto& [k, id] : matches) seen.push_back({id, f.keypoints[k].pt});
    auto r = pnp(seen, T_guess);
    if (!r || r->inliers <= o_.min_tracked) return std::nullopt;
    return r;
  };
  const MapMatches wide = refind(f, T_world_body_pred, o_.relocalize_radius);
  const auto coarse = solve(wide, T_world_body_pred);
  if (!coarse) {
    ctx_.diagnostics().count("relocalization_failures");
    return std::nullopt;
  }
  const Eigen::Isometry3d T_coarse = coarse->T_world_cam * rig_.T_body_left.inverse();
  const MapMatches narrow = refind(f, T_coarse, o_.refind_radius);
  const auto fine = solve(narrow, T_coarse);
  const MapMatches& used = fine ? narrow : wide;
  const PnpResult& best = fine ? *fine : *coarse;
  Relocalized out{best.T_world_cam * rig_.T_body_left.inverse(), {}};
  for (std::size_t i = 0; i < used.size(); ++i)
    if (best.inlier[i]) out.matches.push_back(used[i]);
  ctx_.diagnostics().count("relocalizations");
  const Eigen::Vector3d moved = out.T_world_body.translation() - T_world_body_pred.translation();
  ctx_.diagnostics().warn("relocalized", "relocalized against the map with " + std::to_string(out.matches.size()) +
                                             " landmarks, " + std::to_string(moved.norm()) +
                                             " m from the predicted pose");
  return out;
}

}  // namespace lvio::stereo
