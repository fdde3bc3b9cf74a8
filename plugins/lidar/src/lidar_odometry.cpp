#include "lidar_odometry.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "lvio/so3.hpp"
#include "point_to_plane_factor.hpp"

namespace lvio::lidar {

LidarOdometry::LidarOdometry(PluginContext& ctx, const Eigen::Isometry3d& T_body_lidar, OdometryOptions options)
    : ctx_(ctx), T_body_lidar_(T_body_lidar), o_(std::move(options)), map_(o_.map_keyframes) {}

std::optional<Eigen::Isometry3d> LidarOdometry::predict(Timestamp t) const {
  if (auto p = ctx_.predict_pose(t)) return p;
  history_.follow(ctx_.graph());
  if (auto p = history_.predict(t)) return p;
  const auto kf = ctx_.graph().latest_keyframe();
  return kf ? std::optional<Eigen::Isometry3d>(kf->pose()) : std::nullopt;
}

SweepMotion LidarOdometry::sweep_motion(Timestamp reference, bool* predicted) const {
  if (!o_.deskew) return {};
  constexpr double kSpan = 0.1;  // s: one sweep of a 10 Hz lidar
  auto before = ctx_.predict_pose(reference - from_seconds(kSpan));
  auto at = ctx_.predict_pose(reference);
  double span = kSpan;
  if (predicted) *predicted = before && at;
  if (!before || !at) {  // no IMU, or not this far yet: constant velocity between the last two poses this plugin knows
    if (history_.size() < 2) return {};
    history_.follow(ctx_.graph());
    before = history_.previous().pose;
    at = history_.last().pose;
    span = to_seconds(history_.last().stamp - history_.previous().stamp);
    if (span <= 0) return {};
  }
  const Eigen::Isometry3d delta = before->inverse() * *at;  // the motion over `span`, ending at the reference
  return [delta, span](double dt) { return scaled_motion(delta, dt / span); };
}

ScanFeatures LidarOdometry::features_of(const Scan& scan, Timestamp reference, bool* deskewed) {
  ScopedTimer timer(ctx_.diagnostics(), "features");
  // Ground segmentation needs "up" as z: features are extracted in a level frame L (body rotated so that body_up
  // is z, e.g. KITTI odometry's cam0 body with y down) and brought back to the body frame.
  const Eigen::Matrix3d R_level_body = level_rotation(o_.body_up);
  Eigen::Isometry3d T_level_body = Eigen::Isometry3d::Identity();
  T_level_body.linear() = R_level_body;
  bool predicted = false;
  SweepMotion motion = sweep_motion(reference, &predicted);
  if (deskewed) *deskewed = static_cast<bool>(motion) || !o_.deskew;
  if (o_.deskew && !predicted) ctx_.diagnostics().count("deskews_without_prediction");
  if (motion)
    motion = [motion, T_level_body](double dt) { return T_level_body * motion(dt) * T_level_body.inverse(); };
  ScanFeatures f = extract_features(*scan.cloud, T_level_body * T_body_lidar_, to_seconds(scan.stamp - reference),
                                    motion, o_.model, o_.features);
  for (auto* set : {&f.ground, &f.surface})
    for (auto& p : *set) p = R_level_body.transpose() * p;
  f.ground_plane.head<3>() = R_level_body.transpose() * f.ground_plane.head<3>();
  if (!f.warning.empty()) {
    ctx_.diagnostics().warn(f.ground.empty() ? "no_ground" : "no_planes", f.warning);
    ctx_.diagnostics().count(f.ground.empty() ? "scans_without_ground" : "scans_without_planes");
  }
  return f;
}

std::vector<Eigen::Isometry3d> LidarOdometry::map_poses() const {
  std::vector<Eigen::Isometry3d> poses;
  for (KeyframeId id : map_.keyframes()) {
    const auto kf = ctx_.graph().keyframe(id);
    poses.push_back(kf ? kf->pose() : Eigen::Isometry3d::Identity());
  }
  return poses;
}

void LidarOdometry::remember_pose(Timestamp t, const Eigen::Isometry3d& T) {
  history_.remember(t, KeyframeRelativePose(T, ctx_.graph().latest_keyframe()));
  redeskew_map();
}

void LidarOdometry::on_scan(Timestamp stamp, const PointCloud& cloud) {
  ctx_.diagnostics().count("scans");
  if (cloud.points.empty()) {
    ctx_.diagnostics().count("empty_scans");
    return ctx_.diagnostics().warn("empty_scan", "a scan with no points; skipped");
  }
  Scan scan{stamp, std::make_shared<const PointCloud>(cloud)};
  // A keyframe that came before its scan takes it now; ones the scan has passed get none.
  while (!waiting_.empty() && waiting_.front().stamp < stamp - from_seconds(o_.scan_tolerance)) {
    ctx_.diagnostics().count("keyframes_without_scan");
    answer_without_scan(waiting_.front().id);
    waiting_.pop_front();
  }
  if (!waiting_.empty() && std::abs(to_seconds(waiting_.front().stamp - stamp)) <= o_.scan_tolerance) {
    const KeyframeEvent ev = waiting_.front();
    waiting_.pop_front();
    return attach(ev.id, ev.stamp, scan);
  }
  scans_.push_back(scan);
  // Kept until another plugin's keyframe may still ask for them: its event can come a little after the scan.
  while (scans_.front().stamp < stamp - from_seconds(o_.scan_buffer)) scans_.pop_front();
  if (!first_scan_) first_scan_ = stamp;
  if (o_.keyframes != OdometryOptions::KeyframePolicy::Never || o_.report_frames) track(scans_.back());
}

void LidarOdometry::on_clock(Timestamp stamp) {
  last_clock_ = stamp;
  filling_in_ = false;
}

void LidarOdometry::on_keyframe(const KeyframeEvent& ev) {
  if (ev.created_by == ctx_.instance_name()) return;  // track() attached its scan already
  const auto near = std::find_if(scans_.begin(), scans_.end(), [&](const Scan& s) {
    return std::abs(to_seconds(s.stamp - ev.stamp)) <= o_.scan_tolerance;
  });
  if (near != scans_.end()) {
    const Scan scan = *near;
    scans_.erase(scans_.begin(), near + 1);
    return attach(ev.id, ev.stamp, scan);
  }
  waiting_.push_back(ev);
  ctx_.defer_answer(ev.id);  // its sweep has not come yet: the keyframe's solve waits for it
}

void LidarOdometry::answer_without_scan(KeyframeId id) {
  Transaction tx = ctx_.transaction();
  tx.answer(id);
  ctx_.submit(tx);
}

void LidarOdometry::attach(KeyframeId id, Timestamp stamp, const Scan& scan) {
  const auto kf = ctx_.graph().keyframe(id);
  if (!kf) return answer_without_scan(id);  // removed meanwhile
  bool deskewed = false;
  const ScanFeatures f = features_of(scan, stamp, &deskewed);
  Transaction tx = ctx_.transaction();
  tx.answer(id);
  if (!map_.empty()) {
    ScopedTimer timer(ctx_.diagnostics(), "registration");
    const RegistrationResult reg = register_scan(f, map_, map_poses(), kf->pose(), o_.registration);
    add_factors(id, stamp, reg, tx);
  }
  ctx_.submit(tx);
  remember_pose(stamp, kf->pose());
  add_to_map(id, stamp, scan, f, deskewed);
  ctx_.diagnostics().count("keyframes");
}

void LidarOdometry::add_to_map(KeyframeId id, Timestamp stamp, const Scan& scan, const ScanFeatures& f, bool deskewed) {
  if (f.ground.empty() && f.surface.empty()) return;
  map_.insert(id, f);
  if (!deskewed) undeskewed_.push_back({id, stamp, scan});
  redeskew_map();
}

void LidarOdometry::redeskew_map() {
  // Scans that joined the map before any motion was known (the first ones) are extracted again as soon as it is,
  // before the next registration uses them.
  if (undeskewed_.empty() || !sweep_motion(undeskewed_.back().stamp)) return;
  const auto in_map = map_.keyframes();
  for (const auto& u : std::exchange(undeskewed_, {}))
    if (std::find(in_map.begin(), in_map.end(), u.id) != in_map.end()) map_.replace(u.id, features_of(u.scan, u.stamp));
}

void LidarOdometry::track(const Scan& scan) {
  using Policy = OdometryOptions::KeyframePolicy;
  const auto latest = ctx_.graph().latest_keyframe();
  const Timestamp interval = from_seconds(o_.keyframe_interval * 0.99);
  // when_idle: the keyframe maker's input (the idle clock, in this plugin's own stamp-ordered stream) has been
  // silent for keyframe_interval. Filling in, the lidar also writes the output poses.
  const bool idle = o_.keyframes == Policy::WhenIdle &&
                    scan.stamp - last_clock_.value_or(*first_scan_) >= interval;
  const bool need_keyframe = (o_.keyframes == Policy::Always || idle) &&
                             (!latest || scan.stamp - latest->stamp >= interval);
  const bool report = o_.report_frames || idle;
  if (!need_keyframe && !report) return;
  if (latest && scan.stamp <= latest->stamp) return;  // that keyframe's scan was attached already
  bool deskewed = false;
  const ScanFeatures f = features_of(scan, scan.stamp, &deskewed);
  Eigen::Isometry3d T = predict(scan.stamp).value_or(Eigen::Isometry3d::Identity());
  if (f.ground.empty() && f.surface.empty()) {  // nothing to register: the prediction stands, and no keyframe
    if (report) ctx_.report_frame_pose(scan.stamp, T);
    return;
  }
  RegistrationResult reg;
  if (!map_.empty()) {
    ScopedTimer timer(ctx_.diagnostics(), "registration");
    reg = register_scan(f, map_, map_poses(), T, o_.registration);
    T = reg.T_world_scan;
  }
  if (report) ctx_.report_frame_pose(scan.stamp, T);
  remember_pose(scan.stamp, T);
  if (!need_keyframe) return;
  if (idle && !filling_in_) {
    filling_in_ = true;
    ctx_.diagnostics().warn("filling_in", "the idle clock channel is silent for " + format_number(o_.keyframe_interval) +
                                              " s: the lidar makes the keyframes until it speaks again");
  }

  KeyframeState s = latest.value_or(KeyframeState{});
  s.stamp = scan.stamp;
  s.set_pose(T);
  history_.follow(ctx_.graph());
  if (history_.size() == 2) s.velocity = history_.velocity();
  Transaction tx = ctx_.transaction();
  const KeyframeId id = tx.add_keyframe(s);
  if (!map_.empty()) add_factors(id, scan.stamp, reg, tx);
  ctx_.submit(tx);
  add_to_map(id, scan.stamp, scan, f, deskewed);
  ctx_.diagnostics().count("keyframes");
  ctx_.diagnostics().count("keyframes_made");
}

void LidarOdometry::add_factors(KeyframeId id, Timestamp stamp, const RegistrationResult& reg, Transaction& tx) {
  if (reg.correspondences.empty()) {
    ctx_.diagnostics().count("keyframes_without_factors");
    return ctx_.diagnostics().warn("no_matches", "a scan matched nothing in the local map; no lidar factors");
  }
  // A corridor is one episode, however many keyframes it lasts: one warning when it starts, one with its span.
  // A map of a single sweep, at the start, is thin whatever the scene: a registration against it is softened like
  // any other (below), but its weakness is the map's, not a corridor's, and is not reported.
  // A corridor's walls can hold enough information per match that no direction is degenerate by the threshold,
  // while the axis is still known many times worse than the cross direction: that is reported too.
  if (reg.degenerate_directions > 0) ctx_.diagnostics().count("degenerate_scans");
  const double anisotropy = 1.0 / std::sqrt(std::max(reg.horizontal_ratio, 1e-12));
  if (anisotropy >= o_.corridor_anisotropy) {
    ctx_.diagnostics().count("corridor_scans");
    if (!anisotropic_since_) anisotropic_since_ = stamp;
  } else {
    anisotropic_since_.reset();
  }
  const bool corridor = anisotropic_since_ && to_seconds(stamp - *anisotropic_since_) >= o_.corridor_duration;
  if (map_.size() >= 2)
    ctx_.diagnostics().episode(
        "degenerate", stamp, reg.degenerate_directions > 0 || corridor,
        reg.degenerate_directions > 0
            ? "registration unconstrained in " + std::to_string(reg.degenerate_directions) +
                  " direction(s) (smallest information " + std::to_string(reg.eigenvalues(0)) +
                  " per match); those directions down-weighted"
            : "a corridor: the lidar fixes one horizontal direction " + format_number(std::round(anisotropy * 10) / 10) +
                  " times less precisely than the other");
  const std::vector<double> shares = degenerate_shares(reg, map_, map_poses(), o_.registration);
  std::vector<std::size_t> ground, surface;
  for (std::size_t i = 0; i < reg.correspondences.size(); ++i)
    (reg.correspondences[i].kind == FeatureKind::Ground ? ground : surface).push_back(i);
  const auto add = [&](const std::vector<std::size_t>& indices, double sigma, const std::string& family) {
    for (std::size_t i : indices) {
      const Correspondence& c = reg.correspondences[i];
      // A factor whose information lies along a degenerate direction is softened, so the other sensors decide
      // that direction rather than the few points that happen to see it (the end of a corridor).
      const double weight = std::max(o_.min_degenerate_weight, 1.0 - shares[i]);
      tx.add_factor(
          family, std::make_shared<PointToPlaneFactor>(c.point, c.match.plane, sigma / std::sqrt(weight)),
          {VariableRef::keyframe(id, StateBlock::Rotation), VariableRef::keyframe(id, StateBlock::Position),
           VariableRef::keyframe(c.match.map_keyframe, StateBlock::Rotation),
           VariableRef::keyframe(c.match.map_keyframe, StateBlock::Position)});
    }
    ctx_.diagnostics().count(family + "_factors", static_cast<std::int64_t>(indices.size()));
  };
  add(spread_evenly(ground, o_.max_ground_factors), o_.ground_sigma, "lidar_ground");
  add(spread_evenly(surface, o_.max_surface_factors), o_.surface_sigma, "lidar_surface");
}

}  // namespace lvio::lidar
