#pragma once
// Stamped body-frame IMU samples and preintegration over an arbitrary interval of them: the end points are
// linearly interpolated between the bracketing samples, so a factor spans exactly keyframe i to keyframe j even
// when the camera and IMU clocks do not tick together (KITTI raw).
#include <deque>
#include <optional>

#include "lvio/measurement.hpp"
#include "preintegration.hpp"

namespace lvio::imu {

struct StampedSample {
  Timestamp t = 0;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();  // body frame, m/s²
  Eigen::Vector3d gyr = Eigen::Vector3d::Zero();  // body frame, rad/s
};

// The sample at t, linear between a and b (a.t <= t <= b.t).
StampedSample interpolate(const StampedSample& a, const StampedSample& b, Timestamp t);

// Preintegrates `samples` (sorted by stamp) from t0 to t1; nullopt unless they bracket [t0, t1] and t1 > t0.
std::optional<Preintegration> preintegrate(const std::deque<StampedSample>& samples, Timestamp t0, Timestamp t1,
                                           const Eigen::Vector3d& ba, const Eigen::Vector3d& bg,
                                           const NoiseDensities& noise);

}  // namespace lvio::imu
