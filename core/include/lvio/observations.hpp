#pragma once
// Payloads shared between sources and plugins, or published by plugins for each other, as CustomData with a
// fixed type name. They live in core so a producer and a consumer agree on the layout without linking each other.
#include <Eigen/Geometry>
#include <vector>

#include "lvio/keyframe_state.hpp"

namespace lvio {

// Per keyframe, the image split into rows × cols cells: how many features matched the previous keyframe, and
// their mean image motion (px). Row-major. The adaptive-weight agent reads it as its observation.
struct FeatureGrid {
  KeyframeId keyframe = 0;
  int rows = 0, cols = 0;
  std::vector<float> count, mean_flow_x, mean_flow_y;
};
inline constexpr const char* kFeatureGridType = "lvio.feature_grid";

// Body-frame motion since the previous message, like a wheel-odometry or scan-matching increment, with the
// standard deviations of one increment.
struct OdometryIncrement {
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  double sigma_translation = 0.05;  // m
  double sigma_rotation = 0.005;    // rad
};
inline constexpr const char* kOdometryIncrementType = "lvio.odometry_increment";

}  // namespace lvio
