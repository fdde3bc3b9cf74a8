#pragma once
// The stereo rig as the frontend sees it: two pinhole cameras with optional radial-tangential distortion, the
// right camera's pose in the left's frame and the left camera's pose in the body frame. Everything downstream
// (PnP, triangulation, the factors) works on undistorted normalized coordinates; images and KLT stay distorted.
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <vector>

#include "lvio/calibration.hpp"
#include "reprojection_factor.hpp"

namespace lvio::stereo {

class Camera {
 public:
  Camera() = default;
  explicit Camera(const CameraIntrinsics& k);

  // Distorted pixel -> undistorted normalized (x, y) on the z = 1 plane (Newton iterations on the radtan model).
  Eigen::Vector2d unproject(const Eigen::Vector2d& pixel) const;
  // Undistorted normalized -> distorted pixel.
  Eigen::Vector2d distort_to_pixel(const Eigen::Vector2d& normalized) const;
  // Camera-frame point -> distorted pixel; nullopt behind the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& P) const;
  // Undistorted normalized -> ideal (undistorted) pixel, the space the factors measure in.
  Eigen::Vector2d ideal_pixel(const Eigen::Vector2d& normalized) const {
    return {k_.fx * normalized.x() + k_.cx, k_.fy * normalized.y() + k_.cy};
  }
  bool in_image(const Eigen::Vector2d& pixel, double border = 0) const {
    return pixel.x() >= border && pixel.y() >= border && pixel.x() < width_ - border && pixel.y() < height_ - border;
  }
  const PinholeK& k() const { return k_; }
  int width() const { return width_; }
  int height() const { return height_; }
  bool distorted() const { return distorted_; }

 private:
  // Radial-tangential distortion of a normalized point and its 2×2 Jacobian.
  Eigen::Vector2d distort(const Eigen::Vector2d& n, Eigen::Matrix2d* J) const;
  PinholeK k_;
  int width_ = 0, height_ = 0;
  bool distorted_ = false;
  std::array<double, 5> d_{};  // k1, k2, p1, p2, k3
};

struct StereoRig {
  Camera left, right;
  Eigen::Isometry3d T_left_right = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_body_left = Eigen::Isometry3d::Identity();
  bool rectified = false;

  static StereoRig from(const ChannelCalibration& c);  // throws std::invalid_argument on an unusable calibration
  Eigen::Isometry3d T_body_right() const { return T_body_left * T_left_right; }
  double baseline() const { return T_left_right.translation().norm(); }
};

}  // namespace lvio::stereo
