#pragma once
// Message types of the synthetic source. They travel as CustomData, which is how any new sensor kind reaches
// plugins without a change to core: the source and its consumers share this header, core never sees it. (Its
// odometry increments are core's OdometryIncrement, lvio/observations.hpp, which any odometry source can emit.)
#include <Eigen/Geometry>

namespace lvio::synthetic {

// An absolute position in the world frame, like a GNSS fix already in local ENU.
struct PositionFix {
  static constexpr const char* kType = "synthetic.position_fix";
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double sigma = 1.0;  // m, per axis
};

}  // namespace lvio::synthetic
