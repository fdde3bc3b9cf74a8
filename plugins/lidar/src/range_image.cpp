#include "range_image.hpp"

#include <cmath>

namespace lvio::lidar {
namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kDegToRad = kPi / 180.f;

}  // namespace

void project_scan(const PointCloud& cloud, const ScanModel& model, RangeImage& image) {
  image.rows = model.rows;
  image.columns = model.columns;
  const std::size_t cells = static_cast<std::size_t>(model.rows) * static_cast<std::size_t>(model.columns);
  // assign() keeps the capacity, so a long-lived image allocates once, not per scan.
  image.range.assign(cells, 0.f);
  image.point.assign(cells, -1);
  image.body.resize(cells);
  image.valid = 0;

  const float min_range = static_cast<float>(model.min_range), max_range = static_cast<float>(model.max_range);
  const float bottom = static_cast<float>(model.bottom_angle_deg) * kDegToRad;
  const float inv_resolution = 1.f / (static_cast<float>(model.vertical_resolution_deg) * kDegToRad);
  const float columns_per_rad = static_cast<float>(model.columns) / (2.f * kPi);

  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const LidarPoint& p = cloud.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const float horizontal = std::sqrt(p.x * p.x + p.y * p.y);
    const float r = std::sqrt(horizontal * horizontal + p.z * p.z);
    if (!(r >= min_range && r <= max_range)) continue;

    int row;
    if (cloud.has_ring) {
      row = p.ring;
    } else {
      row = static_cast<int>(std::lround((std::atan2(p.z, horizontal) - bottom) * inv_resolution));
    }
    if (row < 0 || row >= model.rows) continue;
    int column = static_cast<int>((std::atan2(p.y, p.x) + kPi) * columns_per_rad);
    if (column >= model.columns) column -= model.columns;  // azimuth +π is the same cell as −π
    if (column < 0) column = 0;

    const std::size_t c = static_cast<std::size_t>(image.cell(row, column));
    if (image.range[c] == 0.f) {
      ++image.valid;
    } else if (image.range[c] <= r) {
      continue;  // the nearer return of a cell is the one not occluded
    }
    image.range[c] = r;
    image.point[c] = static_cast<std::int32_t>(i);
  }
}

}  // namespace lvio::lidar
