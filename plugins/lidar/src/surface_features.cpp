#include "surface_features.hpp"

#include <algorithm>
#include <cmath>

#include "curvature.hpp"

namespace lvio::lidar {

std::vector<std::int32_t> planar_cells(const RangeImage& image, const std::vector<std::uint8_t>& is_ground,
                                       const FeatureOptions& options) {
  std::vector<std::int32_t> planar;
  const int n = options.curvature_n, cols = image.columns;
  if (n < 1 || cols < 2 * n + 1) return planar;
  std::vector<std::uint8_t> joined(static_cast<std::size_t>(cols));  // column c joined to c + 1
  std::vector<double> window(static_cast<std::size_t>(2 * n + 1));

  for (int row = 0; row < image.rows; ++row) {
    const float* r = image.range.data() + static_cast<std::ptrdiff_t>(row) * cols;
    for (int c = 0; c < cols; ++c) {
      const float a = r[c], b = r[(c + 1) % cols];
      const float step =
          std::min(static_cast<float>(kMaxRangeStep), static_cast<float>(kMaxRelativeRangeStep) * std::min(a, b));
      joined[static_cast<std::size_t>(c)] = a > 0.f && b > 0.f && std::abs(a - b) <= step;
    }
    for (int c = 0; c < cols; ++c) {
      const int cell = image.cell(row, c);
      if (!image.has(cell) || is_ground[static_cast<std::size_t>(cell)]) continue;
      bool whole = true;
      for (int k = -n; k < n && whole; ++k) whole = joined[static_cast<std::size_t>((c + k + cols) % cols)];
      if (!whole) continue;
      for (int k = -n; k <= n; ++k) window[static_cast<std::size_t>(k + n)] = r[(c + k + cols) % cols];
      if (paper_curvature(window.data(), n, options.curvature_a) < options.planar_threshold) planar.push_back(cell);
    }
  }
  return planar;
}

}  // namespace lvio::lidar
