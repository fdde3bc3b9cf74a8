#include "ground_segmentation.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>

namespace lvio::lidar {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
// The range image's equal-spacing model does not match a real beam table (the HDL-64's lower block is spaced
// wider than 0.427°), so some rows stay empty; the next return up the column may be one row further.
constexpr int kMaxRowStep = 2;
constexpr std::size_t kMinCandidates = 3;  // a plane needs three points
constexpr std::size_t kMaxFitPoints = 4000;

}  // namespace

GroundFit segment_ground(const RangeImage& image, double sensor_z, const FeatureOptions& options,
                         std::vector<std::uint8_t>& is_ground) {
  GroundFit fit;
  const std::size_t cells = image.range.size();
  is_ground.assign(cells, 0);
  std::vector<std::uint8_t> candidate(cells, 0);
  const int top = std::min(options.ground_rows, image.rows);
  const float max_slope = static_cast<float>(std::tan(options.ground_slope_deg * kDegToRad));
  const float below = static_cast<float>(sensor_z - kGroundBelowSensor);

  for (int col = 0; col < image.columns; ++col) {
    for (int row = 0; row < top; ++row) {
      const int lo = image.cell(row, col);
      if (!image.has(lo)) continue;
      for (int up = row + 1; up < std::min(top, row + 1 + kMaxRowStep); ++up) {
        const int hi = image.cell(up, col);
        if (!image.has(hi)) continue;
        const Eigen::Vector3f& a = image.body[static_cast<std::size_t>(lo)];
        const Eigen::Vector3f& b = image.body[static_cast<std::size_t>(hi)];
        // Slope in the body frame, so a tilted lidar's beams still find a level road.
        const Eigen::Vector3f d = b - a;
        if (std::abs(d.z()) <= max_slope * std::hypot(d.x(), d.y()) && a.z() < below && b.z() < below) {
          candidate[static_cast<std::size_t>(lo)] = 1;
          candidate[static_cast<std::size_t>(hi)] = 1;
        }
        break;  // only the nearest return above
      }
    }
  }

  // Cell order makes the SAC input, hence its result, the same for the same scan.
  std::vector<std::int32_t> cells_of;
  for (std::size_t c = 0; c < cells; ++c)
    if (candidate[c]) cells_of.push_back(static_cast<std::int32_t>(c));
  fit.candidates = cells_of.size();
  if (fit.candidates < kMinCandidates) {
    fit.failure =
        "no ground: " + std::to_string(fit.candidates) + " returns in level pairs below the lidar (a plane needs 3)";
    return fit;
  }
  // RANSAC scores every hypothesis on every point: on a whole HDL-64 scan (~60k candidates) that is ~20 ms. An
  // evenly strided subset finds the same plane; the inliers are then taken from all candidates by the same rule.
  const std::size_t stride = (fit.candidates + kMaxFitPoints - 1) / kMaxFitPoints;
  pcl::PointCloud<pcl::PointXYZ>::Ptr points(new pcl::PointCloud<pcl::PointXYZ>);
  points->reserve(fit.candidates / stride + 1);
  for (std::size_t i = 0; i < fit.candidates; i += stride) {
    const Eigen::Vector3f& p = image.body[static_cast<std::size_t>(cells_of[i])];
    points->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }

  // random = false (the default) seeds every model PCL builds in segment() with 12345 and RANSAC runs on one
  // thread unless asked otherwise: the same candidates give the same plane, bit for bit.
  pcl::SACSegmentation<pcl::PointXYZ> sac(false);
  sac.setOptimizeCoefficients(true);
  sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setAxis(Eigen::Vector3f::UnitZ());
  sac.setEpsAngle(kGroundMaxTiltDeg * kDegToRad);
  sac.setMaxIterations(options.sac_iterations);
  sac.setDistanceThreshold(options.sac_distance);
  sac.setInputCloud(points);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  sac.segment(inliers, coefficients);
  if (inliers.indices.size() < kMinCandidates || coefficients.values.size() != 4) {
    fit.failure = "no ground: the plane fit failed on " + std::to_string(fit.candidates) + " candidate returns";
    return fit;
  }

  Eigen::Vector4d plane(coefficients.values[0], coefficients.values[1], coefficients.values[2], coefficients.values[3]);
  plane /= plane.head<3>().norm();
  if (plane.z() < 0) plane = -plane;
  fit.plane = plane;
  fit.has_plane = true;
  for (const std::int32_t c : cells_of) {
    const Eigen::Vector3d p = image.body[static_cast<std::size_t>(c)].cast<double>();
    if (std::abs(plane.head<3>().dot(p) + plane.w()) <= options.sac_distance)
      is_ground[static_cast<std::size_t>(c)] = 1;
  }
  return fit;
}

}  // namespace lvio::lidar
