#include "stereo_plugin.hpp"

#include <opencv2/core.hpp>

namespace lvio::stereo {

PluginSpec StereoPlugin::spec() {
  PluginSpec s;
  s.description =
      "Stereo visual odometry: KLT tracking verified by PnP, ORB keyframes, inverse-depth landmarks with "
      "reprojection factors (family visual) in the sliding window; makes the keyframes.";
  s.channels = {{"stereo", "stereo_images", "synchronized left/right grayscale pairs"},
                {"feature_grid", "custom:lvio.feature_grid",
                 "per keyframe, features matched to the previous keyframe and their mean flow per grid cell", true}};
  using P = ParamSpec;
  s.params = {
      P::real("sigma", 1.0, "px", "standard deviation of a visual measurement (residuals are divided by it)", 0.05, 100),
      P::real("huber", 1.0, "px", "Huber threshold of the visual family", 0.01, 1000),
      P::integer("klt_window", 21, "px", "KLT window side", 5, 101),
      P::integer("klt_levels", 3, "levels", "KLT pyramid levels above the full image", 0, 8),
      P::integer("klt_iterations", 30, "iterations", "KLT iterations per level", 1, 1000),
      P::real("klt_back_check", 0.5, "px", "largest forward-backward round-trip error", 0.01, 10),
      P::integer("min_tracked", 20, "points", "tracking is lost at or below this many verified points", 6, 10000),
      P::integer("keyframe_inliers", 120, "points", "a keyframe when fewer PnP inliers remain", 1, 100000),
      P::real("keyframe_interval", 1.0, "s", "longest time without a keyframe", 0.01, 3600),
      P::integer("orb_features", 500, "features", "ORB features per keyframe", 10, 100000),
      P::integer("orb_levels", 4, "levels", "ORB pyramid levels", 1, 16),
      P::real("orb_scale", 1.2, "", "ORB pyramid scale factor", 1.01, 4),
      P::integer("fast_threshold", 14, "grey levels", "FAST threshold", 1, 255),
      P::integer("fast_threshold_min", 7, "grey levels", "FAST threshold in cells that come up short", 1, 255),
      P::integer("bucket_rows", 4, "cells", "rows of the grid ORB features are spread over", 1, 64),
      P::integer("bucket_cols", 8, "cells", "columns of the grid ORB features are spread over", 1, 64),
      P::real("min_feature_distance", 12, "px", "spacing between a new feature and a tracked point", 0, 200),
      P::real("epipolar_tolerance", 1.5, "px", "largest distance of a right match from its epipolar line", 0.01, 50),
      P::real("min_depth", 0.3, "m", "nearest triangulated point", 0.01, 1000),
      P::real("max_depth_baselines", 300, "baselines", "farthest triangulated point", 1, 100000),
      P::real("refind_radius", 15, "px", "search radius around a lost landmark's projection", 0, 500),
      P::integer("refind_hamming", 50, "bits", "largest ORB distance of a re-found landmark", 1, 256),
      P::real("refind_ratio", 0.8, "", "best/second-best distance ratio of a re-found landmark", 0.1, 1),
      P::real("pnp_reprojection", 10, "px", "PnP RANSAC inlier threshold and outlier cut", 0.1, 1000),
      P::real("pnp_refine", 2.0, "px", "reprojection error of the points the final PnP refinement uses", 0.1, 100),
      P::integer("pnp_iterations", 100, "iterations", "PnP RANSAC iterations", 1, 100000),
      P::real("max_residual", 3.0, "px", "observations with a larger residual after a solve are dropped", 0.1, 1000),
      P::boolean("right_factors", true, "right-camera factors at every observing keyframe, not only the host"),
      P::integer("grid_rows", 4, "cells", "rows of the published feature grid", 1, 256),
      P::integer("grid_cols", 12, "cells", "columns of the published feature grid", 1, 256),
      P::integer("threads", 1, "threads", "OpenCV threads (the core already runs one thread per plugin)", 1, 64),
  };
  return s;
}

OdometryOptions options_from(const Params& p) {
  OdometryOptions o;
  auto i = [&](const char* n) { return static_cast<int>(p.get_int(n)); };
  o.sigma_px = p.get_double("sigma");
  o.klt = {i("klt_window"), i("klt_levels"), i("klt_iterations"), p.get_double("klt_back_check")};
  o.min_tracked = i("min_tracked");
  o.keyframe_min_inliers = i("keyframe_inliers");
  o.keyframe_max_interval = p.get_double("keyframe_interval");
  o.orb = {i("orb_features"), i("orb_levels"),  p.get_double("orb_scale"), i("fast_threshold"),
           i("fast_threshold_min"), i("bucket_rows"), i("bucket_cols")};
  o.min_feature_distance = p.get_double("min_feature_distance");
  o.stereo = {p.get_double("epipolar_tolerance"), p.get_double("min_depth"), p.get_double("max_depth_baselines")};
  o.refind_radius = p.get_double("refind_radius");
  o.refind_max_hamming = i("refind_hamming");
  o.refind_ratio = p.get_double("refind_ratio");
  o.pnp.reprojection = p.get_double("pnp_reprojection");
  o.pnp.iterations = i("pnp_iterations");
  o.pnp.refine_threshold = p.get_double("pnp_refine");
  o.max_residual_px = p.get_double("max_residual");
  o.right_factors = p.get_bool("right_factors");
  o.grid_rows = i("grid_rows");
  o.grid_cols = i("grid_cols");
  return o;
}

void StereoPlugin::configure(PluginContext& ctx, const Params& params) {
  ctx_ = &ctx;
  rig_ = StereoRig::from(ctx.calibration(ctx.channel("stereo")));
  cv::setNumThreads(static_cast<int>(params.get_int("threads")));
  FamilyOptions family;
  family.loss = RobustLoss::Huber;
  // The residual is in units of sigma, so the kernel's threshold is the pixel threshold over sigma.
  family.loss_scale = params.get_double("huber") / params.get_double("sigma");
  family.marginalize = false;  // the landmarks stay the plugin's: their old hosts are held fixed instead
  ctx.register_family("visual", family);
  odometry_ = std::make_unique<StereoOdometry>(ctx, rig_, options_from(params));
  ctx.subscribe(ctx.channel("stereo"), [this](const Measurement& m) { on_images(m); });
}

void StereoPlugin::on_images(const Measurement& m) {
  const auto* pair = std::get_if<StereoImages>(&m.payload);
  if (!pair) return ctx_->diagnostics().warn("payload", "ignoring a non-stereo payload on the stereo channel");
  const auto wrap = [](const Image& im) {
    // The measurement is immutable and outlives this callback; OpenCV only reads through the header.
    return cv::Mat(im.height, im.width, CV_8UC1, const_cast<std::uint8_t*>(im.pixels.data()));
  };
  if (pair->left.width != rig_.left.width() || pair->left.height != rig_.left.height() ||
      pair->right.width != pair->left.width || pair->right.height != pair->left.height)
    return ctx_->diagnostics().warn("image_size", "stereo pair size does not match the calibration; frame skipped");
  odometry_->on_frame(m.stamp, wrap(pair->left), wrap(pair->right));
}

void StereoPlugin::on_optimized(const OptimizationEvent& ev) {
  if (ev.report.snapshot) odometry_->on_optimized(*ev.report.snapshot);
}

}  // namespace lvio::stereo
