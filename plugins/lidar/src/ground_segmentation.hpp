#pragma once
// Ground: pairs of vertically adjacent returns whose slope in the body frame is small, then a SAC plane through
// them; the plane's inliers are the ground.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "range_image.hpp"
#include "scan_features.hpp"

namespace lvio::lidar {

struct GroundFit {
  std::size_t candidates = 0;
  bool has_plane = false;
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();  // n·x + d = 0 in the body frame, n.z > 0
  std::string failure;                              // why there is no plane; empty when there is one
};

// A candidate must also lie this far below the lidar's origin (body z), so that flat tops above the sensor
// (ceilings, roofs, a truck's bed at eye level) cannot seed the plane.
inline constexpr double kGroundBelowSensor = 0.3;  // m
// The fitted plane's normal may be at most this far from body z: the vehicle's pitch and roll on a road, not a
// ramp or a wall.
inline constexpr double kGroundMaxTiltDeg = 15.0;

// `sensor_z` is the lidar origin's height in the body frame. Sets is_ground[cell] = 1 for the ground returns
// (is_ground is resized to the image and cleared).
GroundFit segment_ground(const RangeImage& image, double sensor_z, const FeatureOptions& options,
                         std::vector<std::uint8_t>& is_ground);

}  // namespace lvio::lidar
