#pragma once
// Per-frame pose from 3D landmarks and their tracked 2D positions: PnP RANSAC from the predicted pose, then a
// Levenberg-Marquardt refinement on the inliers. This is the check the original lacked (it trusted the motion
// prediction), and it is what rejects KLT tracks that slid onto a different surface.
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "reprojection_factor.hpp"

namespace lvio::stereo {

struct PnpOptions {
  double reprojection = 10.0;  // px, RANSAC inlier threshold and the final outlier cut
  double refine_threshold = 2.0;  // px, points the final refinement uses
  int iterations = 100;
  double confidence = 0.99;
};

struct PnpResult {
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  std::vector<bool> inlier;
  int inliers = 0;
};

class PoseVerifier {
 public:
  explicit PoseVerifier(PnpOptions o = {}) : o_(o) {}
  // `pixels` are undistorted (ideal) pixels of the intrinsics `k`; needs at least 6 points.
  std::optional<PnpResult> solve(const std::vector<Eigen::Vector3d>& world, const std::vector<Eigen::Vector2d>& pixels,
                                 const PinholeK& k, const Eigen::Isometry3d& T_world_cam_guess) const;

 private:
  // One RANSAC + refinement, seeded by the guess when there is one.
  std::optional<PnpResult> attempt(const std::vector<Eigen::Vector3d>& world,
                                   const std::vector<Eigen::Vector2d>& pixels, const PinholeK& k,
                                   const Eigen::Isometry3d* T_world_cam_guess) const;
  PnpOptions o_;
};

}  // namespace lvio::stereo
