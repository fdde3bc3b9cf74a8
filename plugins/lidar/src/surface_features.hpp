#pragma once
// Plane (surface) returns: non-ground returns whose range profile along their ring is nearly straight by the
// paper's curvature.
#include <cstdint>
#include <vector>

#include "range_image.hpp"
#include "scan_features.hpp"

namespace lvio::lidar {

// Two neighbours on a ring belong to different surfaces (an occlusion edge, not a plane) when their ranges differ
// by more than this fraction of the nearer one or by more than kMaxRangeStep.
inline constexpr double kMaxRelativeRangeStep = 0.1;
inline constexpr double kMaxRangeStep = 1.0;  // m

// Cells (in cell order) whose 2n+1 ring neighbours are all occupied and joined without an occlusion edge, that are
// not ground, and whose curvature is below options.planar_threshold. A ring wraps around at ±π.
std::vector<std::int32_t> planar_cells(const RangeImage& image, const std::vector<std::uint8_t>& is_ground,
                                       const FeatureOptions& options);

}  // namespace lvio::lidar
