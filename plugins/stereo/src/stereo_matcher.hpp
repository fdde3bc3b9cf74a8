#pragma once
// Left-to-right correspondences by KLT (sub-pixel, which is what depth accuracy needs: one pixel of disparity is
// 5 % of depth at 20 m on KITTI), checked against the epipolar geometry of T_left_right, then triangulated.
// Works the same for a rectified pair (a row search) and a distorted one (the epipolar line in undistorted
// normalized coordinates).
#include <optional>
#include <vector>

#include "camera_model.hpp"
#include "disparity_refiner.hpp"
#include "klt_tracker.hpp"

namespace lvio::stereo {

struct StereoOptions {
  // Zncc: on a rectified pair the KLT match is refined by ZNCC (disparity_refiner.hpp); a distorted pair keeps
  // KLT's. Not the default: on drive_0013 it lowers the disparity deficit against the Velodyne (-0.30 -> -0.23 px
  // on the left half) but stereo alone gets worse (ATE 0.324 -> 0.352 m, end-point ratio 1.015 -> 1.018).
  enum class Disparity { Zncc, Klt } disparity = Disparity::Klt;
  RefineOptions refine;
  double epipolar_tolerance = 1.5;  // px, distance of the right point from the epipolar line
  double min_depth = 0.3;           // m
  double max_depth_baselines = 300;  // deeper points carry too little disparity to be worth a landmark
};

struct StereoMatch {
  Eigen::Vector2d left_normalized;  // undistorted, z = 1 plane of the left camera
  Eigen::Vector2d right_pixel;      // undistorted (ideal) pixel in the right camera, what the factor measures
  double depth = 0;                 // m along the left camera's z axis
};

class StereoMatcher {
 public:
  StereoMatcher(const StereoRig& rig, const KltTracker& klt, StereoOptions o = {});
  // One entry per left pixel; nullopt where no consistent right match exists.
  std::vector<std::optional<StereoMatch>> match(const Pyramid& left, const Pyramid& right,
                                                const std::vector<cv::Point2f>& left_pixels,
                                                const std::vector<double>& depth_hints = {}) const;
  // Depth of a correspondence given in undistorted normalized coordinates; nullopt if it fails the checks.
  std::optional<double> triangulate(const Eigen::Vector2d& left_n, const Eigen::Vector2d& right_n) const;
  double max_depth() const { return o_.max_depth_baselines * rig_.baseline(); }

 private:
  const StereoRig& rig_;
  const KltTracker& klt_;
  StereoOptions o_;
  DisparityRefiner refiner_;
  bool refine_ = false;        // ZNCC asked for, and the pair is rectified
  Eigen::Matrix3d essential_;  // x_leftᵀ E x_right = 0
};

}  // namespace lvio::stereo
