// Lidar depth for the landmarks a keyframe creates (lidar_depth.hpp). They are taken at the next keyframe: by then
// every sweep around the first has come, whatever the order of a sweep and an image with the same stamp, and none
// of those landmarks has entered the graph yet (a landmark enters with its second keyframe).
#include "stereo_odometry.hpp"

namespace lvio::stereo {
namespace {

// One sweep of a 10 Hz lidar: a farther sweep is not this image's.
constexpr double kSweepPeriod = 0.1;  // s
// The motion during the sweep is the last frame-to-frame motion; one older than this says little about it.
constexpr double kMaxMotionSpan = 0.3;  // s

}  // namespace

void StereoOdometry::await_lidar_depths(KeyframeId kf, Timestamp stamp, const Eigen::Isometry3d& T_world_body,
                                        const std::vector<NewPoint>& points, const std::vector<LandmarkId>& ids) {
  PendingDepths p;
  p.keyframe = kf;
  p.stamp = stamp;
  if (!history_.empty()) {
    const StampedPose last = history_.last();
    const double dt = to_seconds(stamp - last.stamp);
    if (dt > 0 && dt <= kMaxMotionSpan) {
      p.delta = last.pose.inverse() * T_world_body;
      p.span = dt;
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i) p.points.emplace_back(ids[i], points[i]);
  pending_depths_ = std::move(p);
  sweeps_->drop_before(stamp - from_seconds(kSweepPeriod));
}

void StereoOdometry::attach_lidar_depths() {
  if (!pending_depths_) return;
  ScopedTimer t(ctx_.diagnostics(), "lidar_depth");
  const PendingDepths p = std::move(*pending_depths_);
  pending_depths_.reset();
  const SweepBuffer::Sweep* sweep = sweeps_->nearest(p.stamp, kSweepPeriod);
  if (!sweep) return ctx_.diagnostics().count("keyframes_without_sweep");
  const auto host = ctx_.graph().keyframe(p.keyframe);  // its newest estimate: the map moves with it
  const double exposure =
      o_.exposure == OdometryOptions::Exposure::LidarTrigger ? 0.0 : to_seconds(p.stamp - sweep->stamp);
  const SweepDepth depth(
      *sweep, exposure, [&p](double dt) { return scaled_motion(p.delta, dt / p.span); }, rig_.left, rig_.T_body_left,
      o_.lidar);
  const double fb = rig_.left.k().fx * rig_.baseline();
  for (const auto& [id, point] : p.points) {
    Landmark* l = map_.find(id);
    if (!l || l->variable != 0) continue;
    const auto z = depth.at_stereo({point.pixel.x, point.pixel.y}, point.match.left_normalized, point.match.depth, fb);
    if (!z) continue;
    // Both depths, each weighted by its information: the host stereo factor's, linearized at its best fit.
    l->depth_prior = std::make_shared<InverseDepthPriorFactor>(z->depth, z->sigma);
    const double info_stereo = l->host_factor ? host_information(*l->host_factor, l->inverse_depth) : 0.0;
    const double info_lidar = 1.0 / (l->depth_prior->sigma() * l->depth_prior->sigma());
    l->inverse_depth =
        (info_stereo * l->inverse_depth + info_lidar * l->depth_prior->inverse_depth()) / (info_stereo + info_lidar);
    if (host) l->world = LandmarkMap::world_point(*l, host->pose(), rig_.T_body_left);
    ctx_.diagnostics().count("lidar_depths");
  }
}

}  // namespace lvio::stereo
