#include "camera_model.hpp"

#include <stdexcept>

namespace lvio::stereo {

Camera::Camera(const CameraIntrinsics& k)
    : k_{k.fx, k.fy, k.cx, k.cy}, width_(k.width), height_(k.height), distorted_(k.distorted) {
  if (distorted_) d_ = {k.radtan[0], k.radtan[1], k.radtan[2], k.radtan[3], k.k3};
}

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& n, Eigen::Matrix2d* J) const {
  const double x = n.x(), y = n.y(), r2 = x * x + y * y;
  const double k1 = d_[0], k2 = d_[1], p1 = d_[2], p2 = d_[3], k3 = d_[4];
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const Eigen::Vector2d out(x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                            y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
  if (J) {
    const double dradial_dr2 = k1 + r2 * (2 * k2 + 3 * r2 * k3);
    (*J)(0, 0) = radial + 2 * x * x * dradial_dr2 + 2 * p1 * y + 6 * p2 * x;
    (*J)(0, 1) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
    (*J)(1, 0) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
    (*J)(1, 1) = radial + 2 * y * y * dradial_dr2 + 6 * p1 * y + 2 * p2 * x;
  }
  return out;
}

Eigen::Vector2d Camera::unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d target((pixel.x() - k_.cx) / k_.fx, (pixel.y() - k_.cy) / k_.fy);
  if (!distorted_) return target;
  // Newton from the distorted point itself: the radtan map is close to identity over the image, so a handful of
  // steps reach machine precision even in KITTI's raw corners (k1 ≈ -0.37).
  Eigen::Vector2d n = target;
  for (int i = 0; i < 20; ++i) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d e = distort(n, &J) - target;
    if (e.squaredNorm() < 1e-24) break;
    n -= J.inverse() * e;
  }
  return n;
}

Eigen::Vector2d Camera::distort_to_pixel(const Eigen::Vector2d& normalized) const {
  const Eigen::Vector2d d = distorted_ ? distort(normalized, nullptr) : normalized;
  return {k_.fx * d.x() + k_.cx, k_.fy * d.y() + k_.cy};
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& P) const {
  if (P.z() < 1e-3) return std::nullopt;
  const Eigen::Vector2d n = P.head<2>() / P.z();
  // Far outside the image the polynomial folds back on itself; such points are not visible anyway.
  if (distorted_ && n.squaredNorm() > 4.0) return std::nullopt;
  return distort_to_pixel(n);
}

StereoRig StereoRig::from(const ChannelCalibration& c) {
  if (c.cameras.size() < 2) throw std::invalid_argument("stereo calibration needs two cameras (left, right)");
  for (const auto& k : c.cameras)
    if (k.fx <= 0 || k.fy <= 0 || k.width <= 0 || k.height <= 0)
      throw std::invalid_argument("stereo calibration: a camera has no focal length or image size");
  StereoRig rig;
  rig.left = Camera(c.cameras[0]);
  rig.right = Camera(c.cameras[1]);
  rig.T_left_right = c.T_left_right;
  rig.T_body_left = c.T_body_sensor;
  rig.rectified = c.rectified;
  if (rig.baseline() < 1e-3) throw std::invalid_argument("stereo calibration: baseline is zero");
  return rig;
}

}  // namespace lvio::stereo
