#pragma once
// Motion compensation: each return moved into the body frame at the reference time,
//   p_body_ref = motion(t) · T_body_sensor · p_sensor,  t = scan_offset + time_offset.
#include <Eigen/Geometry>
#include <vector>

#include "range_image.hpp"
#include "scan_features.hpp"

namespace lvio::lidar {

// The motion is evaluated at knots 1 ms apart over the scan's time span and the transformed point is interpolated
// linearly between the two knots around its time. That is exact for a constant-velocity translation and, for a
// rotation rate ω, off by at most r·(ω·1 ms)²/8 (4 µm at 30 m and 1 rad/s), while it calls the motion ~100 times
// per sweep instead of once per return (it may be an IMU integration).
class Deskewer {
 public:
  Deskewer(const SweepMotion& motion, const Eigen::Isometry3d& T_body_sensor, double t_min, double t_max);
  Eigen::Vector3f apply(const Eigen::Vector3f& p_sensor, double t) const;

 private:
  std::vector<Eigen::Matrix<double, 3, 4>> knots_;  // T_ref_sensor at t0_ + k·step
  double t0_ = 0;
  double inv_step_ = 0;
};

// Point time of a return: the cloud's offset when it has per-point times and the value is finite, else 0.
double point_time(const PointCloud& cloud, const LidarPoint& p, double scan_offset);

// Fills image.body for every occupied cell.
void deskew_image(const PointCloud& cloud, const Eigen::Isometry3d& T_body_sensor, double scan_offset,
                  const SweepMotion& motion, RangeImage& image);

}  // namespace lvio::lidar
