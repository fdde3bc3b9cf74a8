#include "stereo_odometry.hpp"

#include "lvio/diagnostics.hpp"
#include "lvio/so3.hpp"

#include <algorithm>

namespace lvio::stereo {

StereoOdometry::StereoOdometry(PluginContext& ctx, const StereoRig& rig, OdometryOptions o)
    : ctx_(ctx), rig_(rig), o_(o), klt_(o.klt), orb_(o.orb), stereo_(rig_, klt_, o.stereo), pnp_(o.pnp) {}

void StereoOdometry::use_lidar(const Eigen::Isometry3d& T_body_lidar) {
  sweeps_.emplace(rig_.left, rig_.T_body_left, T_body_lidar);
}

void StereoOdometry::on_scan(Timestamp stamp, const PointCloud& cloud) {
  if (!sweeps_) return;
  ScopedTimer t(ctx_.diagnostics(), "sweep");
  sweeps_->add(stamp, cloud);
}

Eigen::Isometry3d StereoOdometry::predict(Timestamp stamp, bool* from_predictor) const {
  if (auto p = ctx_.predict_pose(stamp)) {
    *from_predictor = true;
    // The predictor integrates from the last keyframe, up to a second back; only its motion since the last
    // frame is used, on that frame's verified pose, so the IMU noise of one frame interval enters, not of a second
    // (on the simulated drive the absolute prediction was off by up to 1.5 degrees and lost every KLT track).
    if (!history_.empty())
      if (auto p_last = ctx_.predict_pose(history_.last().stamp)) return history_.last().pose * p_last->inverse() * *p;
    return *p;
  }
  *from_predictor = false;
  return history_.predict(stamp).value_or(Eigen::Isometry3d::Identity());
}

void StereoOdometry::track(const Pyramid& pyramid, const Eigen::Isometry3d& T_world_body_pred) {
  ScopedTimer t(ctx_.diagnostics(), "track");
  const Eigen::Isometry3d T_cam_world = (T_world_body_pred * rig_.T_body_left).inverse();
  std::vector<cv::Point2f> from, to;
  from.reserve(tracks_.size());
  to.reserve(tracks_.size());
  for (const Track& tr : tracks_) {
    from.push_back(tr.pixel);
    // Seeding at the landmark's predicted projection keeps KLT in its basin under fast motion; where the
    // projection is off-image the previous position is the better guess.
    cv::Point2f seed = tr.pixel;
    if (const Landmark* l = map_.find(tr.landmark)) {
      if (auto p = rig_.left.project(T_cam_world * l->world); p && rig_.left.in_image(*p))
        seed = cv::Point2f(static_cast<float>(p->x()), static_cast<float>(p->y()));
    }
    to.push_back(seed);
  }
  std::vector<unsigned char> ok;
  klt_.track(previous_, pyramid, from, to, ok);
  std::vector<Track> kept;
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    if (ok[i] && map_.find(tracks_[i].landmark)) kept.push_back({tracks_[i].landmark, to[i]});
  tracks_ = std::move(kept);
  ctx_.diagnostics().count("tracked_points", static_cast<std::int64_t>(tracks_.size()));
}

std::optional<PnpResult> StereoOdometry::pnp(const std::vector<Track>& seen,
                                             const Eigen::Isometry3d& T_world_body_pred) {
  std::vector<Eigen::Vector3d> world;
  std::vector<Eigen::Vector2d> pixels;
  for (const Track& tr : seen) {
    world.push_back(map_.find(tr.landmark)->world);
    pixels.push_back(rig_.left.ideal_pixel(rig_.left.unproject({tr.pixel.x, tr.pixel.y})));
  }
  return pnp_.solve(world, pixels, rig_.left.k(), T_world_body_pred * rig_.T_body_left);
}

std::optional<Eigen::Isometry3d> StereoOdometry::verify(const Eigen::Isometry3d& T_world_body_pred) {
  ScopedTimer t(ctx_.diagnostics(), "pnp");
  last_inliers_ = 0;
  const auto r = pnp(tracks_, T_world_body_pred);
  if (!r) return std::nullopt;
  std::vector<Track> kept;
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    if (r->inlier[i]) kept.push_back(tracks_[i]);
  tracks_ = std::move(kept);
  last_inliers_ = r->inliers;
  ctx_.diagnostics().count("pnp_inliers", r->inliers);
  return r->T_world_cam * rig_.T_body_left.inverse();
}

// Relative to the newest keyframe as this plugin's map knows it, so that the frames move with it when a solve does;
// a new keyframe takes the earlier frames along (make_keyframe), so they move together and keep the motion tracking
// measured.
void StereoOdometry::remember(Timestamp stamp, const Eigen::Isometry3d& T_world_body) {
  history_.remember(stamp, keyframes_.empty() ? KeyframeRelativePose(T_world_body, std::nullopt)
                                              : KeyframeRelativePose(T_world_body, keyframes_.back(), last_keyframe_pose_));
}

void StereoOdometry::lose_tracking(Timestamp stamp, const char* why) {
  ctx_.diagnostics().count("tracking_losses");
  ctx_.diagnostics().warn("tracking_lost", "tracking lost at t = " + std::to_string(to_seconds(stamp)) + " s (" +
                                               why + "); re-initializing from the stereo pair");
  tracks_.clear();
  initialized_ = false;
}

void StereoOdometry::on_frame(Timestamp stamp, const cv::Mat& left, const cv::Mat& right) {
  ScopedTimer total(ctx_.diagnostics(), "frame");
  ctx_.diagnostics().count("frames");
  Pyramid pyramid = klt_.pyramid(left);
  const Eigen::Isometry3d T_pred = predict(stamp, &predictor_active_);
  Eigen::Isometry3d T = T_pred;
  const double gap = history_.empty() ? 0.0 : to_seconds(stamp - history_.last().stamp);
  if (initialized_ && predictor_active_ && gap > o_.max_frame_gap) {
    // KLT's templates are as old as the gap, and the predictor carried the pose through it: restart there and
    // relocalize against the map (make_keyframe). Without a predictor KLT from constant velocity is the best bet.
    ctx_.diagnostics().count("gap_restarts");
    ctx_.diagnostics().warn("image_gap", "no images for " + std::to_string(gap) + " s before t = " +
                                             std::to_string(to_seconds(stamp)) +
                                             " s; restarting from the predicted pose");
    tracks_.clear();
    initialized_ = false;
  }
  if (initialized_) {
    track(pyramid, T_pred);
    std::optional<Eigen::Isometry3d> verified;
    if (static_cast<int>(tracks_.size()) > o_.min_tracked) verified = verify(T_pred);
    if (verified && last_inliers_ > o_.min_tracked) {
      T = *verified;
    } else {
      lose_tracking(stamp, verified ? "too few PnP inliers" : "too few tracked points");
    }
  }
  if (!initialized_) {
    // A restart keyframe at the predicted pose; without a predictor the new segment is its own gauge.
    initialized_ = make_keyframe(stamp, T, pyramid, left, right, true);
  } else if (last_inliers_ < o_.keyframe_min_inliers ||
             to_seconds(stamp - last_keyframe_stamp_) >= o_.keyframe_max_interval - 1e-3) {
    make_keyframe(stamp, T, pyramid, left, right, false);
  }
  remember(stamp, T);
  ctx_.report_frame_pose(stamp, T);
  previous_ = std::move(pyramid);
  if (!initialized_ || last_keyframe_stamp_ == stamp) report_texture(stamp);
}

// Checked at each keyframe, when the tracked points peak (between keyframes they decay by design), and while lost.
// The scene gives too little texture when tracking is lost, when even a keyframe leaves fewer points than a keyframe
// asks for, or under half as many as keyframes usually have (the median of the last kTypicalKeyframes): a pose
// from half the points has √2 times the error, and on the simulator's texture-poor stretch keyframes keep above
// keyframe_inliers for seconds at a third of their usual count.
void StereoOdometry::report_texture(Timestamp stamp) {
  const int n = initialized_ ? static_cast<int>(tracks_.size()) : 0;
  int typical = 0;
  if (!recent_tracked_.empty()) {
    std::vector<int> sorted(recent_tracked_.begin(), recent_tracked_.end());
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    typical = sorted[sorted.size() / 2];
  }
  if (initialized_) recent_tracked_.push_back(n);
  if (recent_tracked_.size() > kTypicalKeyframes) recent_tracked_.pop_front();
  const bool poor = n < o_.keyframe_min_inliers || 2 * n < typical;
  ctx_.diagnostics().episode("texture_poor", stamp, poor,
                             std::to_string(n) + " tracked points (usually " + std::to_string(typical) +
                                 "; a keyframe asks for " + std::to_string(o_.keyframe_min_inliers) + ")");
}

}  // namespace lvio::stereo
