#pragma once
// The scan in sensor geometry: one cell per (row, column), holding the nearest return that fell into it, and,
// once deskewed, that return in the body frame at the reference time.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "lvio/measurement.hpp"
#include "scan_features.hpp"

namespace lvio::lidar {

struct RangeImage {
  int rows = 0;
  int columns = 0;
  std::vector<float> range;           // sensor range (m); 0 marks an empty cell
  std::vector<std::int32_t> point;    // index into the cloud's points; −1 when empty
  std::vector<Eigen::Vector3f> body;  // deskewed point in the body frame; meaningful where range > 0
  std::size_t valid = 0;              // cells holding a return

  int cell(int row, int column) const { return row * columns + column; }
  bool has(int cell) const { return range[static_cast<std::size_t>(cell)] > 0.f; }
};

// Resets `image` to the model's size (reusing its memory) and bins the finite returns within the range window.
void project_scan(const PointCloud& cloud, const ScanModel& model, RangeImage& image);

}  // namespace lvio::lidar
