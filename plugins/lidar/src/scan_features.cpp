#include "scan_features.hpp"

#include "deskew.hpp"
#include "ground_segmentation.hpp"
#include "range_image.hpp"
#include "surface_features.hpp"
#include "voxel_downsample.hpp"

namespace lvio::lidar {
namespace {

std::string check(const ScanModel& m, const FeatureOptions& o) {
  if (m.rows <= 0 || m.columns <= 0 || !(m.vertical_resolution_deg > 0) || !(m.min_range <= m.max_range))
    return "bad scan model: rows, columns and vertical resolution must be positive, min_range <= max_range";
  if (o.curvature_n < 1 || o.sac_iterations < 1 || !(o.sac_distance > 0))
    return "bad feature options: curvature_n and sac_iterations must be >= 1, sac_distance > 0";
  return {};
}

void append(std::string& warning, const std::string& part) {
  if (!warning.empty()) warning += "; ";
  warning += part;
}

}  // namespace

ScanFeatures extract_features(const PointCloud& cloud, const Eigen::Isometry3d& T_body_sensor, double scan_offset,
                              const SweepMotion& motion, const ScanModel& model, const FeatureOptions& options) {
  ScanFeatures out;
  out.input_points = cloud.points.size();
  out.warning = check(model, options);
  if (!out.warning.empty()) return out;

  // One image per thread, reused: a scan costs no allocation once the first has sized it.
  thread_local RangeImage image;
  thread_local std::vector<std::uint8_t> is_ground;
  project_scan(cloud, model, image);
  out.valid_points = image.valid;
  deskew_image(cloud, T_body_sensor, scan_offset, motion, image);

  const GroundFit ground = segment_ground(image, T_body_sensor.translation().z(), options, is_ground);
  out.ground_candidates = ground.candidates;
  out.has_ground_plane = ground.has_plane;
  out.ground_plane = ground.plane;
  if (!ground.has_plane) append(out.warning, ground.failure);

  const std::vector<std::int32_t> planar = planar_cells(image, is_ground, options);
  out.planar_candidates = planar.size();
  if (planar.empty())
    append(out.warning, "no planar points among " + std::to_string(image.valid) + " returns in the range window");

  std::vector<std::int32_t> ground_cells;
  for (std::size_t c = 0; c < is_ground.size(); ++c)
    if (is_ground[c]) ground_cells.push_back(static_cast<std::int32_t>(c));
  out.ground = voxel_downsample(image, ground_cells, options.ground_voxel);
  out.surface = voxel_downsample(image, planar, options.surface_voxel);
  return out;
}

}  // namespace lvio::lidar
