#pragma once
// The paper's lidar residual: a scan point's distance to the plane through its 3 nearest map points. The plane is
// held in the body frame of the map keyframe it was taken from, so the factor ties the scan's keyframe to that
// keyframe and both move in the window, rather than pinning the scan to a frozen world map.
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

namespace lvio::lidar {

// A plane n·x + d = 0 with |n| = 1.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;
  double distance(const Eigen::Vector3d& x) const { return normal.dot(x) + offset; }
};

// r = (n · (R_mᵀ (R_s p + p_s − p_m)) + d) / σ, in metres over σ. Parameter blocks: scan keyframe rotation
// (x, y, z, w), its position, map keyframe rotation, its position. Analytic Jacobians: a scan adds hundreds.
class PointToPlaneFactor final : public ceres::SizedCostFunction<1, 4, 3, 4, 3> {
 public:
  PointToPlaneFactor(const Eigen::Vector3d& point_in_scan, const Plane& plane_in_map, double sigma_m);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d point_;
  Plane plane_;
  double inv_sigma_;
};

}  // namespace lvio::lidar
