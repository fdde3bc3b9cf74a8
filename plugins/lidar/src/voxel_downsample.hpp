#pragma once
// PCL's VoxelGrid (the centroid of each occupied voxel): deterministic, unlike ApproximateVoxelGrid's hash
// collisions, and the returned order follows the voxel index.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "range_image.hpp"

namespace lvio::lidar {

// The body points of `cells`, one per voxel of side `leaf` (m); all of them when leaf ≤ 0.
std::vector<Eigen::Vector3d> voxel_downsample(const RangeImage& image, const std::vector<std::int32_t>& cells,
                                              double leaf);

}  // namespace lvio::lidar
