#include "stereo_matcher.hpp"

#include <cmath>

#include "lvio/so3.hpp"

namespace lvio::stereo {

StereoMatcher::StereoMatcher(const StereoRig& rig, const KltTracker& klt, StereoOptions o)
    : rig_(rig), klt_(klt), o_(o), refiner_(o.refine) {
  essential_ = skew(rig_.T_left_right.translation()) * rig_.T_left_right.rotation();
  // The calibration says whether the pair is rectified (undistorted, same rows): only then is the row search valid.
  refine_ = rig_.rectified && o_.disparity == StereoOptions::Disparity::Zncc;
}

std::optional<double> StereoMatcher::triangulate(const Eigen::Vector2d& left_n, const Eigen::Vector2d& right_n) const {
  const Eigen::Vector3d fl(left_n.x(), left_n.y(), 1.0), fr(right_n.x(), right_n.y(), 1.0);
  // Epipolar distance, in right-image pixels.
  const Eigen::Vector3d line = essential_.transpose() * fl;
  const double dist = std::abs(line.dot(fr)) / line.head<2>().norm() * rig_.right.k().fx;
  if (!(dist <= o_.epipolar_tolerance)) return std::nullopt;
  // d_l fl = R d_r fr + t, least squares in the two depths (the midpoint method).
  const Eigen::Matrix3d R = rig_.T_left_right.rotation();
  Eigen::Matrix<double, 3, 2> A;
  A.col(0) = fl;
  A.col(1) = -R * fr;
  const Eigen::Vector2d d = A.colPivHouseholderQr().solve(rig_.T_left_right.translation());
  if (!(d[0] >= o_.min_depth && d[0] <= max_depth() && d[1] > 0)) return std::nullopt;
  return d[0];
}

std::vector<std::optional<StereoMatch>> StereoMatcher::match(const Pyramid& left, const Pyramid& right,
                                                             const std::vector<cv::Point2f>& left_pixels,
                                                             const std::vector<double>& depth_hints) const {
  std::vector<std::optional<StereoMatch>> out(left_pixels.size());
  std::vector<cv::Point2f> seeds(left_pixels.size());
  const Eigen::Isometry3d T_right_left = rig_.T_left_right.inverse();
  std::vector<Eigen::Vector2d> left_n(left_pixels.size());
  for (std::size_t i = 0; i < left_pixels.size(); ++i) {
    left_n[i] = rig_.left.unproject({left_pixels[i].x, left_pixels[i].y});
    // Seed at the hinted depth (a tracked landmark) or, for new points, at a mid-range depth: the pyramid then
    // covers the disparity of both near and far points.
    const double depth = i < depth_hints.size() && depth_hints[i] > 0 ? depth_hints[i] : 20.0 * rig_.baseline();
    const auto p = rig_.right.project(T_right_left * (Eigen::Vector3d(left_n[i].x(), left_n[i].y(), 1.0) * depth));
    seeds[i] = p && rig_.right.in_image(*p) ? cv::Point2f(static_cast<float>(p->x()), static_cast<float>(p->y()))
                                            : left_pixels[i];
  }
  std::vector<unsigned char> ok;
  klt_.track(left, right, left_pixels, seeds, ok);
  for (std::size_t i = 0; i < left_pixels.size(); ++i) {
    if (!ok[i]) continue;
    if (refine_) {
      const auto refined = refiner_.refine(left[0], right[0], left_pixels[i], seeds[i]);
      if (!refined) continue;
      seeds[i] = *refined;
    }
    const Eigen::Vector2d right_n = rig_.right.unproject({seeds[i].x, seeds[i].y});
    const auto depth = triangulate(left_n[i], right_n);
    if (!depth) continue;
    out[i] = StereoMatch{left_n[i], rig_.right.ideal_pixel(right_n), *depth};
  }
  return out;
}

}  // namespace lvio::stereo
