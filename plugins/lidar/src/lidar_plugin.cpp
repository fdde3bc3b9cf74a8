// The plugin glue: parameters, calibration, subscriptions and the two factor families. The work is in
// LidarOdometry.
#include "lidar_plugin.hpp"

#include <pcl/console/print.h>

#include "lvio/param_table.hpp"

namespace lvio::lidar {

namespace {

const ParamTable<OdometryOptions>& table() {
  using O = OdometryOptions;
  using F = O&;
  using Policy = O::KeyframePolicy;
  static const ParamTable<O> t =
      ParamTable<O>()
          .integer<int>("rows", [](F o) -> int& { return o.model.rows; }, "beams", "range image rows (HDL-64: 64, VLP-16: 16)", 1, 512)
          .integer<int>("columns", [](F o) -> int& { return o.model.columns; }, "cells", "range image columns per turn", 16, 100000)
          .real("bottom_angle", [](F o) -> double& { return o.model.bottom_angle_deg; }, "deg", "elevation of the lowest beam", -90, 90)
          .real("vertical_resolution", [](F o) -> double& { return o.model.vertical_resolution_deg; }, "deg",
                "elevation between beams", 0.01, 45)
          .real("min_range", [](F o) -> double& { return o.model.min_range; }, "m", "nearer returns are dropped (the vehicle)", 0, 1000)
          .real("max_range", [](F o) -> double& { return o.model.max_range; }, "m", "farther returns are dropped", 0.1, 10000)
          .integer<int>("ground_rows", [](F o) -> int& { return o.features.ground_rows; }, "beams",
                        "only beams below this row can be ground", 1, 512)
          .real("ground_slope", [](F o) -> double& { return o.features.ground_slope_deg; }, "deg",
                "steepest slope between adjacent ground returns", 0, 89)
          .integer<int>("sac_iterations", [](F o) -> int& { return o.features.sac_iterations; }, "iterations",
                        "RANSAC iterations of the ground plane", 1, 100000)
          .real("sac_distance", [](F o) -> double& { return o.features.sac_distance; }, "m",
                "ground candidates farther from the plane are not ground", 0.001, 10)
          .real("curvature_a", [](F o) -> double& { return o.features.curvature_a; }, "", "a in the paper's curvature", 1e-6, 1e6)
          .integer<int>("curvature_n", [](F o) -> int& { return o.features.curvature_n; }, "points",
                        "n: the curvature looks 2n+1 points along the ring", 1, 50)
          .real("planar_threshold", [](F o) -> double& { return o.features.planar_threshold; }, "",
                "a point is planar below this curvature", 0, 1e6)
          .real("ground_voxel", [](F o) -> double& { return o.features.ground_voxel; }, "m", "voxel leaf of ground features", 0.01, 100)
          .real("surface_voxel", [](F o) -> double& { return o.features.surface_voxel; }, "m", "voxel leaf of plane features", 0.01, 100)
          .integer("map_keyframes", &O::map_keyframes, "keyframes", "lidar keyframes in the local map", 1, 100)
          .real("max_neighbour_distance", [](F o) -> double& { return o.registration.match.max_neighbour_distance; }, "m",
                "the 3 nearest map points must be this close", 0.01, 100)
          .real("max_point_distance", [](F o) -> double& { return o.registration.max_point_distance; }, "m",
                "a point this far from its plane is an outlier", 0.01, 100)
          .real("huber", [](F o) -> double& { return o.registration.huber; }, "m",
                "Huber threshold of registration and of both lidar families", 0.001, 100)
          .integer<int>("iterations", [](F o) -> int& { return o.registration.iterations; }, "iterations",
                        "Gauss-Newton iterations per registration step", 1, 1000)
          .real("degeneracy_threshold", [](F o) -> double& { return o.registration.degeneracy_threshold; }, "",
                "information per match (rotations as displacement at 10 m) below which a direction is degenerate", 0, 1e6)
          .real("corridor_anisotropy", &O::corridor_anisotropy, "",
                "report a corridor when one horizontal direction is this many times less precise (standard "
                "deviation) than the other in the registrations",
                1, 1e6)
          .real("corridor_duration", &O::corridor_duration, "s", "for at least this long", 0, 3600)
          .real("ground_sigma", &O::ground_sigma, "m", "point-to-plane noise of ground factors", 1e-4, 100)
          .real("surface_sigma", &O::surface_sigma, "m", "point-to-plane noise of surface factors", 1e-4, 100)
          .integer("max_ground_factors", &O::max_ground_factors, "factors", "ground factors per keyframe (0: no limit)", 0, 1000000)
          .integer("max_surface_factors", &O::max_surface_factors, "factors", "surface factors per keyframe (0: no limit)", 0,
                   1000000)
          .real("scan_tolerance", &O::scan_tolerance, "s", "a scan this close to a keyframe's stamp is that keyframe's scan", 0, 10)
          .real("scan_buffer", &O::scan_buffer, "s", "scans kept for keyframes whose events come after them", 0.1, 60)
          .choice("create_keyframes", &O::keyframes,
                  "never: attach scans to other plugins' keyframes; always: a keyframe every keyframe_interval "
                  "(lidar alone, lidar + IMU); when_idle: while the idle_clock channel is silent for keyframe_interval",
                  std::vector<std::pair<std::string, Policy>>{
                      {"never", Policy::Never}, {"always", Policy::Always}, {"when_idle", Policy::WhenIdle}})
          .real("keyframe_interval", &O::keyframe_interval, "s", "see create_keyframes", 0.01, 3600)
          .boolean("report_frames", &O::report_frames, "report one output pose per scan (when no camera reports frames)")
          .boolean("deskew", &O::deskew, "undo the motion during a sweep (IMU prediction, else constant velocity)")
          .vector3("body_up", &O::body_up, "", "the up direction in the body frame (KITTI odometry's cam0: [0, -1, 0])");
  return t;
}

}  // namespace

PluginSpec LidarPlugin::spec() {
  PluginSpec s;
  s.description =
      "Lidar: the paper's plane features (curvature on the range image, SAC ground), scan-to-map registration "
      "in two steps, and point-to-plane factors (families lidar_ground, lidar_surface) in the local window.";
  s.channels = {{"lidar", "point_cloud", "one sweep per message, stamped mid-sweep; per-point ring and time used"},
                {"idle_clock", "any",
                 "create_keyframes: when_idle only: the keyframe maker's input (the camera); its silence starts the "
                 "filling in"}};
  s.params = table().specs();
  return s;
}

void LidarPlugin::configure(PluginContext& ctx, const Params& p) {
  OdometryOptions o = table().fill(p);
  if (o.model.min_range >= o.model.max_range)
    throw ConfigError(p.where("min_range") + ": must be below max_range (" + format_number(o.model.max_range) + ")");
  if (o.features.ground_rows > o.model.rows)
    throw ConfigError(p.where("ground_rows") + ": at most rows (" + std::to_string(o.model.rows) + ")");
  if (o.body_up.norm() < 1e-6) throw ConfigError(p.where("body_up") + ": expected a non-zero 3-vector [x, y, z]");
  o.body_up.normalize();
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
