#include "deskew.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lvio::lidar {
namespace {

constexpr double kKnotStep = 1e-3;  // s
constexpr int kMaxKnots = 1001;     // bounds the work when a cloud carries absurd times

Eigen::Matrix<double, 3, 4> as_matrix(const Eigen::Isometry3d& T) { return T.matrix().topRows<3>(); }

}  // namespace

Deskewer::Deskewer(const SweepMotion& motion, const Eigen::Isometry3d& T_body_sensor, double t_min, double t_max) {
  t0_ = t_min;
  if (!motion) {
    knots_.push_back(as_matrix(T_body_sensor));
    return;
  }
  const double span = std::max(0.0, t_max - t_min);
  const int intervals = std::min(kMaxKnots - 1, static_cast<int>(std::ceil(span / kKnotStep)));
  const double step = intervals > 0 ? span / intervals : 0.0;
  inv_step_ = step > 0 ? 1.0 / step : 0.0;
  knots_.reserve(static_cast<std::size_t>(intervals) + 1);
  for (int k = 0; k <= intervals; ++k) knots_.push_back(as_matrix(motion(t_min + k * step) * T_body_sensor));
}

Eigen::Vector3f Deskewer::apply(const Eigen::Vector3f& p_sensor, double t) const {
  const Eigen::Vector4d p(p_sensor.x(), p_sensor.y(), p_sensor.z(), 1.0);
  if (knots_.size() == 1) return (knots_[0] * p).cast<float>();
  const double u = std::clamp((t - t0_) * inv_step_, 0.0, static_cast<double>(knots_.size() - 1));
  const std::size_t k = std::min(static_cast<std::size_t>(u), knots_.size() - 2);
  const double w = u - static_cast<double>(k);
  return ((1.0 - w) * (knots_[k] * p) + w * (knots_[k + 1] * p)).cast<float>();
}

double point_time(const PointCloud& cloud, const LidarPoint& p, double scan_offset) {
  return scan_offset + (cloud.has_time && std::isfinite(p.time_offset) ? static_cast<double>(p.time_offset) : 0.0);
}

void deskew_image(const PointCloud& cloud, const Eigen::Isometry3d& T_body_sensor, double scan_offset,
                  const SweepMotion& motion, RangeImage& image) {
  double t_min = std::numeric_limits<double>::infinity(), t_max = -t_min;
  for (const std::int32_t i : image.point) {
    if (i < 0) continue;
    const double t = point_time(cloud, cloud.points[static_cast<std::size_t>(i)], scan_offset);
    t_min = std::min(t_min, t);
    t_max = std::max(t_max, t);
  }
  if (t_min > t_max) return;  // empty image
  const Deskewer deskewer(motion, T_body_sensor, t_min, t_max);
  for (std::size_t c = 0; c < image.point.size(); ++c) {
    if (image.point[c] < 0) continue;
    const LidarPoint& p = cloud.points[static_cast<std::size_t>(image.point[c])];
    image.body[c] = deskewer.apply(Eigen::Vector3f(p.x, p.y, p.z), point_time(cloud, p, scan_offset));
  }
}

}  // namespace lvio::lidar
