// The plugin glue: parameters, calibration, subscriptions and the two factor families. The work is in
// LidarOdometry.
#include "lidar_plugin.hpp"

#include <pcl/console/print.h>

namespace lvio::lidar {

PluginSpec LidarPlugin::spec() {
  PluginSpec s;
  s.description =
      "Lidar: the paper's plane features (curvature on the range image, SAC ground), scan-to-map registration "
      "in two steps, and point-to-plane factors (families lidar_ground, lidar_surface) in the local window.";
  s.channels = {{"lidar", "point_cloud", "one sweep per message, stamped mid-sweep; per-point ring and time used"},
                {"idle_clock", "any",
                 "create_keyframes: when_idle only: the keyframe maker's input (the camera); its silence starts the "
                 "filling in"}};
  using P = ParamSpec;
  s.params = {
      P::integer("rows", 64, "beams", "range image rows (HDL-64: 64, VLP-16: 16)", 1, 512),
      P::integer("columns", 1800, "cells", "range image columns per turn", 16, 100000),
      P::real("bottom_angle", -24.9, "deg", "elevation of the lowest beam", -90, 90),
      P::real("vertical_resolution", 0.427, "deg", "elevation between beams", 0.01, 45),
      P::real("min_range", 3.0, "m", "nearer returns are dropped (the vehicle)", 0, 1000),
      P::real("max_range", 80.0, "m", "farther returns are dropped", 0.1, 10000),
      P::integer("ground_rows", 60, "beams", "only beams below this row can be ground", 1, 512),
      P::real("ground_slope", 10, "deg", "steepest slope between adjacent ground returns", 0, 89),
      P::integer("sac_iterations", 100, "iterations", "RANSAC iterations of the ground plane", 1, 100000),
      P::real("sac_distance", 0.1, "m", "ground candidates farther from the plane are not ground", 0.001, 10),
      P::real("curvature_a", 10, "", "a in the paper's curvature", 1e-6, 1e6),
      P::integer("curvature_n", 5, "points", "n: the curvature looks 2n+1 points along the ring", 1, 50),
      P::real("planar_threshold", 1.0, "", "a point is planar below this curvature", 0, 1e6),
      P::real("ground_voxel", 0.8, "m", "voxel leaf of ground features", 0.01, 100),
      P::real("surface_voxel", 0.4, "m", "voxel leaf of plane features", 0.01, 100),
      P::integer("map_keyframes", 3, "keyframes", "lidar keyframes in the local map", 1, 100),
      P::real("max_neighbour_distance", 1.5, "m", "the 3 nearest map points must be this close", 0.01, 100),
      P::real("max_point_distance", 1.0, "m", "a point this far from its plane is an outlier", 0.01, 100),
      P::real("huber", 0.1, "m", "Huber threshold of registration and of both lidar families", 0.001, 100),
      P::integer("iterations", 6, "iterations", "Gauss-Newton iterations per registration step", 1, 1000),
      P::real("degeneracy_threshold", 0.001, "",
              "information per match (rotations as displacement at 10 m) below which a direction is degenerate",
              0, 1e6),
      P::real("ground_sigma", 0.05, "m", "point-to-plane noise of ground factors", 1e-4, 100),
      P::real("surface_sigma", 0.05, "m", "point-to-plane noise of surface factors", 1e-4, 100),
      P::integer("max_ground_factors", 200, "factors", "ground factors per keyframe (0: no limit)", 0, 1000000),
      P::integer("max_surface_factors", 600, "factors", "surface factors per keyframe (0: no limit)", 0, 1000000),
      P::real("scan_tolerance", 0.05, "s", "a scan this close to a keyframe's stamp is that keyframe's scan", 0, 10),
      P::real("scan_buffer", 1.0, "s", "scans kept for keyframes whose events come after them", 0.1, 60),
      P::text("create_keyframes", "never",
              "never: attach scans to other plugins' keyframes; always: a keyframe every keyframe_interval "
              "(lidar alone, lidar + IMU); when_idle: while the idle_clock channel is silent for keyframe_interval",
              {"never", "always", "when_idle"}),
      P::real("keyframe_interval", 0.5, "s", "see create_keyframes", 0.01, 3600),
      P::boolean("report_frames", false, "report one output pose per scan (when no camera reports frames)"),
      P::boolean("deskew", true, "undo the motion during a sweep (IMU prediction, else constant velocity)"),
      P::reals("body_up", "[0, 0, 1]", "", "the up direction in the body frame (KITTI odometry's cam0: [0, -1, 0])"),
  };
  return s;
}

void LidarPlugin::configure(PluginContext& ctx, const Params& p) {
  OdometryOptions o;
  auto i = [&](const char* n) { return static_cast<int>(p.get_int(n)); };
  o.model = {i("rows"), i("columns"), p.get_double("bottom_angle"), p.get_double("vertical_resolution"),
             p.get_double("min_range"), p.get_double("max_range")};
  if (o.model.min_range >= o.model.max_range)
    throw ConfigError(p.where("min_range") + ": must be below max_range (" + format_number(o.model.max_range) + ")");
  if (i("ground_rows") > o.model.rows)
    throw ConfigError(p.where("ground_rows") + ": at most rows (" + std::to_string(o.model.rows) + ")");
  o.features = {i("ground_rows"),          p.get_double("ground_slope"),     i("sac_iterations"),
                p.get_double("sac_distance"), p.get_double("curvature_a"),   i("curvature_n"),
                p.get_double("planar_threshold"), p.get_double("ground_voxel"), p.get_double("surface_voxel")};
  o.registration.iterations = i("iterations");
  o.registration.huber = p.get_double("huber");
  o.registration.max_point_distance = p.get_double("max_point_distance");
  o.registration.degeneracy_threshold = p.get_double("degeneracy_threshold");
  o.registration.match.max_neighbour_distance = p.get_double("max_neighbour_distance");
  o.map_keyframes = static_cast<std::size_t>(p.get_int("map_keyframes"));
  o.ground_sigma = p.get_double("ground_sigma");
  o.surface_sigma = p.get_double("surface_sigma");
  o.max_ground_factors = static_cast<std::size_t>(p.get_int("max_ground_factors"));
  o.max_surface_factors = static_cast<std::size_t>(p.get_int("max_surface_factors"));
  o.scan_tolerance = p.get_double("scan_tolerance");
  o.scan_buffer = p.get_double("scan_buffer");
  const std::string& policy = p.get_string("create_keyframes");
  using Policy = OdometryOptions::KeyframePolicy;
  o.keyframes = policy == "always" ? Policy::Always : policy == "when_idle" ? Policy::WhenIdle : Policy::Never;
  o.keyframe_interval = p.get_double("keyframe_interval");
  o.report_frames = p.get_bool("report_frames");
  o.deskew = p.get_bool("deskew");
  const auto& up = p.get_doubles("body_up");
  if (up.size() != 3 || Eigen::Vector3d(up[0], up[1], up[2]).norm() < 1e-6)
    throw ConfigError(p.where("body_up") + ": expected a non-zero 3-vector [x, y, z]");
  o.body_up = Eigen::Vector3d(up[0], up[1], up[2]).normalized();
  o.registration.world_up = o.body_up;  // the world is the first keyframe's body frame, or level with it
  // A failed ground fit is reported by the plugin as one warning kind; PCL would print each one to stderr.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);

  for (const auto& [family, sigma] : {std::pair{"lidar_ground", o.ground_sigma}, {"lidar_surface", o.surface_sigma}}) {
    FamilyOptions f;
    f.loss = RobustLoss::Huber;
    f.loss_scale = o.registration.huber / sigma;  // residuals are whitened
    ctx.register_family(family, f);
  }
  const std::string channel = ctx.channel("lidar");
  odometry_ = std::make_unique<LidarOdometry>(ctx, ctx.calibration(channel).T_body_sensor, o);
  ctx.subscribe(channel, [this, &ctx](const Measurement& m) {
    const auto* cloud = std::get_if<PointCloud>(&m.payload);
    if (!cloud) return ctx.diagnostics().warn("payload", "ignoring a non-point-cloud payload on the lidar channel");
    odometry_->on_scan(m.stamp, *cloud);
  });
  if (o.keyframes == OdometryOptions::KeyframePolicy::WhenIdle)
    ctx.subscribe(ctx.channel("idle_clock"), [this](const Measurement& m) { odometry_->on_clock(m.stamp); });
}

void LidarPlugin::on_keyframe(const KeyframeEvent& ev) { odometry_->on_keyframe(ev); }

}  // namespace lvio::lidar
