#include "stereo_plugin.hpp"

#include <opencv2/core.hpp>

#include "lvio/param_table.hpp"

namespace lvio::stereo {

namespace {

// The plugin's parameters, bound by name to the fields they fill; defaults are those of the structs.
const ParamTable<PluginOptions>& table() {
  using O = PluginOptions;
  using F = O&;
  static const ParamTable<O> t =
      ParamTable<O>()
          .real("sigma", [](F o) -> double& { return o.odometry.sigma_px; }, "px",
                "standard deviation of a visual measurement (residuals are divided by it)", 0.05, 100)
          .real("huber", &O::huber_px, "px", "Huber threshold of the visual family", 0.01, 1000)
          .integer<int>("klt_window", [](F o) -> int& { return o.odometry.klt.window; }, "px", "KLT window side", 5, 101)
          .integer<int>("klt_levels", [](F o) -> int& { return o.odometry.klt.levels; }, "levels",
                        "KLT pyramid levels above the full image", 0, 8)
          .integer<int>("klt_iterations", [](F o) -> int& { return o.odometry.klt.iterations; }, "iterations",
                        "KLT iterations per level", 1, 1000)
          .real("klt_back_check", [](F o) -> double& { return o.odometry.klt.back_check; }, "px",
                "largest forward-backward round-trip error", 0.01, 10)
          .integer<int>("min_tracked", [](F o) -> int& { return o.odometry.min_tracked; }, "points",
                        "tracking is lost at or below this many verified points", 6, 10000)
          .integer<int>("keyframe_inliers", [](F o) -> int& { return o.odometry.keyframe_min_inliers; }, "points",
                        "a keyframe when fewer PnP inliers remain", 1, 100000)
          .real("keyframe_interval", [](F o) -> double& { return o.odometry.keyframe_max_interval; }, "s",
                "longest time without a keyframe", 0.01, 3600)
          .integer<int>("orb_features", [](F o) -> int& { return o.odometry.orb.features; }, "features",
                        "ORB features per keyframe", 10, 100000)
          .integer<int>("orb_levels", [](F o) -> int& { return o.odometry.orb.levels; }, "levels", "ORB pyramid levels",
                        1, 16)
          .real("orb_scale", [](F o) -> double& { return o.odometry.orb.scale; }, "", "ORB pyramid scale factor", 1.01, 4)
          .integer<int>("fast_threshold", [](F o) -> int& { return o.odometry.orb.fast_threshold; }, "grey levels",
                        "FAST threshold", 1, 255)
          .integer<int>("fast_threshold_min", [](F o) -> int& { return o.odometry.orb.fast_threshold_min; },
                        "grey levels", "FAST threshold in cells that come up short", 1, 255)
          .integer<int>("bucket_rows", [](F o) -> int& { return o.odometry.orb.cell_rows; }, "cells",
                        "rows of the grid ORB features are spread over", 1, 64)
          .integer<int>("bucket_cols", [](F o) -> int& { return o.odometry.orb.cell_cols; }, "cells",
                        "columns of the grid ORB features are spread over", 1, 64)
          .real("min_feature_distance", [](F o) -> double& { return o.odometry.min_feature_distance; }, "px",
                "spacing between a new feature and a tracked point", 0, 200)
          .choice<StereoOptions::Disparity>("disparity", [](F o) -> StereoOptions::Disparity& { return o.odometry.stereo.disparity; },
                  "left-right matching on a rectified pair: KLT refined by ZNCC along the row (zncc), or KLT alone",
                  std::vector<std::pair<std::string, StereoOptions::Disparity>>{{"zncc", StereoOptions::Disparity::Zncc},
                                                                               {"klt", StereoOptions::Disparity::Klt}})
          .real("min_zncc", [](F o) -> double& { return o.odometry.stereo.refine.min_score; }, "",
                "zncc: weakest correlation accepted as a match", -1, 1)
          .real("epipolar_tolerance", [](F o) -> double& { return o.odometry.stereo.epipolar_tolerance; }, "px",
                "largest distance of a right match from its epipolar line", 0.01, 50)
          .real("min_depth", [](F o) -> double& { return o.odometry.stereo.min_depth; }, "m",
                "nearest triangulated point", 0.01, 1000)
          .real("max_depth_baselines", [](F o) -> double& { return o.odometry.stereo.max_depth_baselines; },
                "baselines", "farthest triangulated point", 1, 100000)
          .real("refind_radius", [](F o) -> double& { return o.odometry.refind_radius; }, "px",
                "search radius around a lost landmark's projection", 0, 500)
          .integer<int>("refind_hamming", [](F o) -> int& { return o.odometry.refind_max_hamming; }, "bits",
                        "largest ORB distance of a re-found landmark", 1, 256)
          .real("relocalize_radius", [](F o) -> double& { return o.odometry.relocalize_radius; }, "px",
                "after a restart with a predictor: search radius around a landmark's predicted projection", 1, 1000)
          .real("max_frame_gap", [](F o) -> double& { return o.odometry.max_frame_gap; }, "s",
                "with a predictor, a longer silence of the camera restarts tracking from the predicted pose", 0, 1e6)
          .real("refind_ratio", [](F o) -> double& { return o.odometry.refind_ratio; }, "",
                "best/second-best distance ratio of a re-found landmark", 0.1, 1)
          .real("pnp_reprojection", [](F o) -> double& { return o.odometry.pnp.reprojection; }, "px",
                "PnP RANSAC inlier threshold and outlier cut", 0.1, 1000)
          .real("pnp_refine", [](F o) -> double& { return o.odometry.pnp.refine_threshold; }, "px",
                "reprojection error of the points the final PnP refinement uses", 0.1, 100)
          .integer<int>("pnp_iterations", [](F o) -> int& { return o.odometry.pnp.iterations; }, "iterations",
                        "PnP RANSAC iterations", 1, 100000)
          .real("max_residual", [](F o) -> double& { return o.odometry.max_residual_px; }, "px",
                "observations with a larger residual after a solve are dropped", 0.1, 1000)
          .real("bearing_only_disparity", [](F o) -> double& { return o.odometry.bearing_only_disparity; }, "px",
                "a stereo match with less disparity gives its landmark a bearing only, no depth", 0, 1000)
          .boolean("right_factors", [](F o) -> bool& { return o.odometry.right_factors; },
                   "right-camera factors at every observing keyframe, not only the host")
          .integer<int>("grid_rows", [](F o) -> int& { return o.odometry.grid_rows; }, "cells",
                        "rows of the published feature grid", 1, 256)
          .integer<int>("grid_cols", [](F o) -> int& { return o.odometry.grid_cols; }, "cells",
                        "columns of the published feature grid", 1, 256)
          .boolean("lidar_depth", [](F o) -> bool& { return o.odometry.lidar_depth; },
                   "new landmarks take their depth from the lidar channel's sweep where its returns surround them "
                   "(family lidar_depth)")
          .choice<OdometryOptions::Exposure>(
              "exposure", [](F o) -> OdometryOptions::Exposure& { return o.odometry.exposure; },
              "lidar_depth: an image was exposed at its stamp (stamp), or at the stamp of the sweep that triggered it "
              "(lidar_trigger)",
              std::vector<std::pair<std::string, OdometryOptions::Exposure>>{
                  {"stamp", OdometryOptions::Exposure::Stamp}, {"lidar_trigger", OdometryOptions::Exposure::LidarTrigger}})
          .real("lidar_range_sigma", [](F o) -> double& { return o.odometry.lidar.range_sigma; }, "m",
                "lidar_depth: standard deviation of a return's range", 0.001, 10)
          .integer("threads", &O::threads, "threads",
                   "OpenCV threads for KLT, ORB and PnP (the tracks do not depend on the count)", 1, 64);
  return t;
}

}  // namespace

PluginSpec StereoPlugin::spec() {
  PluginSpec s;
  s.description =
      "Stereo visual odometry: KLT tracking verified by PnP, ORB keyframes, inverse-depth landmarks with "
      "reprojection factors (family visual) in the sliding window; makes the keyframes.";
  s.channels = {{"stereo", "stereo_images", "synchronized left/right grayscale pairs"},
                {"lidar", "point_cloud", "lidar_depth only: the sweeps whose returns give new landmarks their depth"},
                {"feature_grid", "custom:lvio.feature_grid",
                 "per keyframe, features matched to the previous keyframe and their mean flow per grid cell", true}};
  s.params = table().specs();
  return s;
}

PluginOptions plugin_options_from(const Params& p) { return table().fill(p); }
OdometryOptions options_from(const Params& p) { return plugin_options_from(p).odometry; }

void StereoPlugin::configure(PluginContext& ctx, const Params& params) {
  ctx_ = &ctx;
  rig_ = StereoRig::from(ctx.calibration(ctx.channel("stereo")));
  const PluginOptions o = plugin_options_from(params);
  cv::setNumThreads(o.threads);
  FamilyOptions family;
  family.loss = RobustLoss::Huber;
  // The residual is in units of sigma, so the kernel's threshold is the pixel threshold over sigma.
  family.loss_scale = o.huber_px / o.odometry.sigma_px;
  family.marginalize = false;  // the landmarks stay the plugin's: their old hosts are held fixed instead
  ctx.register_family("visual", family);
  odometry_ = std::make_unique<StereoOdometry>(ctx, rig_, o.odometry);
  ctx.subscribe(ctx.channel("stereo"), [this](const Measurement& m) { on_images(m); });
  if (o.odometry.lidar_depth) {
    FamilyOptions depth;
    depth.loss = RobustLoss::Huber;
    depth.loss_scale = 1.0;  // σ: a depth further from the views' than its own σ counts linearly
    depth.marginalize = false;  // on the plugin's landmarks, like the visual family
    ctx.register_family("lidar_depth", depth);
    const std::string lidar = ctx.channel("lidar");
    odometry_->use_lidar(ctx.calibration(lidar).T_body_sensor);
    ctx.subscribe(lidar, [this](const Measurement& m) {
      if (const auto* cloud = std::get_if<PointCloud>(&m.payload)) odometry_->on_scan(m.stamp, *cloud);
    });
  }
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
