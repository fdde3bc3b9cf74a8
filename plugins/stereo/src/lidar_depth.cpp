#include "lidar_depth.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace lvio::stereo {
namespace {

// Sweeps kept at most, whatever drop_before says: 5 s of a 10 Hz lidar (a camera silent that long makes no
// keyframe to ask for them).
constexpr std::size_t kMaxSweeps = 50;
// Returns that project this far outside the image are kept too: the motion to the exposure may bring them in.
constexpr double kViewMargin = 100;  // px
// A return timed further than this from its sweep's stamp is not from a spinning lidar's sweep: it is dropped.
constexpr float kMaxReturnTime = 0.5f;  // s
// A surface that a ray meets at under 1 degree gives no usable depth (its sigma is over 50 times a return's), and a
// plane that fits returns on both sides of a depth edge runs along the rays.
const double kMinIncidenceCos = std::sin(M_PI / 180);

}  // namespace

SweepBuffer::SweepBuffer(const Camera& camera, const Eigen::Isometry3d& T_body_camera,
                         const Eigen::Isometry3d& T_body_lidar)
    : camera_(camera), T_camera_body_(T_body_camera.inverse()), T_body_lidar_(T_body_lidar) {}

void SweepBuffer::add(Timestamp stamp, const PointCloud& cloud) {
  Sweep s;
  s.stamp = stamp;
  const Eigen::Isometry3f T_body_lidar = T_body_lidar_.cast<float>();
  const Eigen::Isometry3d T_camera_lidar = T_camera_body_ * T_body_lidar_;
  for (const LidarPoint& p : cloud.points) {
    const Eigen::Vector3d P = T_camera_lidar * Eigen::Vector3d(p.x, p.y, p.z);
    const float t = cloud.has_time && std::isfinite(p.time_offset) ? p.time_offset : 0.0f;
    if (P.z() < 0.1 || std::abs(t) > kMaxReturnTime) continue;
    const auto px = camera_.project(P);
    if (!px || !camera_.in_image(*px, -kViewMargin)) continue;
    s.body.push_back(T_body_lidar * Eigen::Vector3f(p.x, p.y, p.z));
    s.time.push_back(t);
  }
  sweeps_.push_back(std::move(s));
  while (sweeps_.size() > kMaxSweeps) sweeps_.pop_front();
}

void SweepBuffer::drop_before(Timestamp t) {
  while (!sweeps_.empty() && sweeps_.front().stamp < t) sweeps_.pop_front();
}

const SweepBuffer::Sweep* SweepBuffer::nearest(Timestamp t, double max_gap) const {
  const Sweep* best = nullptr;
  double gap = max_gap;
  for (const Sweep& s : sweeps_) {
    const double g = std::abs(to_seconds(s.stamp - t));
    if (g <= gap) {
      gap = g;
      best = &s;
    }
  }
  return best;
}

SweepDepth::SweepDepth(const SweepBuffer::Sweep& sweep, double exposure_after_stamp, const Motion& motion,
                       const Camera& camera, const Eigen::Isometry3d& T_body_camera, LidarDepthOptions o)
    : camera_(&camera), o_(o), zbuffer_(static_cast<std::size_t>(camera.width()) * camera.height(), -1) {
  // The motion is evaluated at knots 0.25 ms apart rather than per return (a camera's share of a sweep spans a few
  // tens of ms): at 15 m/s the nearest knot is within 2 mm of the return's own time.
  constexpr double kKnot = 0.00025;  // s
  const Eigen::Isometry3d T_camera_body = T_body_camera.inverse();
  float t_min = 0, t_max = 0;
  if (!sweep.time.empty()) {
    const auto [lo, hi] = std::minmax_element(sweep.time.begin(), sweep.time.end());
    t_min = *lo;
    t_max = *hi;
  }
  const auto knot = [&](float t) { return static_cast<long>(std::lround((t - exposure_after_stamp) / kKnot)); };
  const long k0 = knot(t_min);
  std::vector<std::optional<Eigen::Isometry3f>> knots(static_cast<std::size_t>(knot(t_max) - k0 + 1));
  auto transform_at = [&](float t) -> const Eigen::Isometry3f& {
    const long k = knot(t);
    auto& T = knots[static_cast<std::size_t>(k - k0)];
    if (!T) T = (T_camera_body * motion(static_cast<double>(k) * kKnot)).cast<float>();
    return *T;
  };
  points_.reserve(sweep.body.size());
  for (std::size_t i = 0; i < sweep.body.size(); ++i) {
    const Eigen::Vector3f P = transform_at(sweep.time[i]) * sweep.body[i];
    if (P.z() < 0.1f) continue;
    const auto px = camera_->project(P.cast<double>());
    if (!px || !camera_->in_image(*px)) continue;
    const std::size_t cell = static_cast<std::size_t>(px->y()) * camera_->width() + static_cast<std::size_t>(px->x());
    int& z = zbuffer_[cell];
    if (z < 0 || P.z() < points_[static_cast<std::size_t>(z)].z()) {
      z = static_cast<int>(points_.size());
      points_.push_back(P);
    }
  }
}

namespace {

struct Hit {
  int du, dv;  // px from the feature
  Eigen::Vector3d P;
};

struct Plane {
  Eigen::Vector3d normal, mean;
  double rms;  // m, of the returns about it
};

// The least-squares plane through returns that surround the feature (some above, below, left and right of it, so
// that the plane is interpolated at the ray, not extrapolated) and do not lie on one line (a single ring leaves the
// plane's tilt about that line free).
std::optional<Plane> fit_plane(const std::vector<Hit>& hits) {
  if (hits.size() < 3) return std::nullopt;
  bool above = false, below = false, left = false, right = false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Hit& h : hits) {
    above |= h.dv < 0;
    below |= h.dv > 0;
    left |= h.du < 0;
    right |= h.du > 0;
    mean += h.P;
  }
  if (!(above && below && left && right)) return std::nullopt;
  const double n = static_cast<double>(hits.size());
  mean /= n;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Hit& h : hits) scatter += (h.P - mean) * (h.P - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
  if (!(es.eigenvalues()(1) > 1e-6 * es.eigenvalues()(2))) return std::nullopt;
  return Plane{es.eigenvectors().col(0), mean, std::sqrt(std::max(0.0, es.eigenvalues()(0)) / n)};
}

}  // namespace

std::optional<DepthSample> SweepDepth::at(const Eigen::Vector2d& pixel, const Eigen::Vector2d& normalized, double z_lo,
                                          double z_hi) const {
  const int u0 = static_cast<int>(pixel.x()), v0 = static_cast<int>(pixel.y());
  std::vector<Hit> hits;
  for (int dv = -o_.half_height; dv <= o_.half_height; ++dv)
    for (int du = -o_.half_width; du <= o_.half_width; ++du) {
      const int u = u0 + du, v = v0 + dv;
      if (u < 0 || v < 0 || u >= camera_->width() || v >= camera_->height()) continue;
      const int z = zbuffer_[static_cast<std::size_t>(v) * camera_->width() + static_cast<std::size_t>(u)];
      if (z >= 0) hits.push_back({du, dv, points_[static_cast<std::size_t>(z)].cast<double>()});
    }
  if (hits.empty()) return std::nullopt;
  // The returns split into runs of depth without a step; the surface is the nearest run within [z_lo, z_hi]. Where
  // that run does not surround the feature (a slanted surface such as the road ahead steps in depth from ring to
  // ring), all the returns' plane, if they lie on one to within their noise.
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.P.z() < b.P.z(); });
  std::size_t begin = 0, end = 1;
  for (;; begin = end++) {
    while (end < hits.size() && hits[end].P.z() <= hits[end - 1].P.z() * (1 + o_.depth_step)) ++end;
    if (hits[end - 1].P.z() >= z_lo || end == hits.size()) break;
  }
  const std::vector<Hit> run(hits.begin() + static_cast<std::ptrdiff_t>(begin),
                             hits.begin() + static_cast<std::ptrdiff_t>(end));
  std::optional<Plane> plane = fit_plane(run);
  if (plane) {
    hits = run;
  } else {
    plane = fit_plane(hits);
    if (plane && plane->rms > 3 * o_.range_sigma) plane.reset();
  }
  if (!plane) return std::nullopt;
  const double z_min = hits.front().P.z(), z_max = hits.back().P.z();
  const Eigen::Vector3d ray(normalized.x(), normalized.y(), 1.0);
  const double cos_incidence = std::abs(plane->normal.dot(ray)) / ray.norm();
  if (!(cos_incidence > kMinIncidenceCos)) return std::nullopt;
  // The ray s·(x, y, 1) meets n·P = n·mean at z = s; not beyond the returns it was fitted to.
  const double depth = plane->normal.dot(plane->mean) / plane->normal.dot(ray);
  if (!(depth >= z_min * (1 - o_.depth_step) && depth <= z_max * (1 + o_.depth_step))) return std::nullopt;
  if (!(depth >= z_lo && depth <= z_hi)) return std::nullopt;
  // The plane's offset is as uncertain as a return's range, or as the returns' spread about it where that is
  // larger (foliage, a rounded car body); along the ray that grows as the ray grazes the plane.
  const double sigma_along_plane_normal = std::hypot(o_.range_sigma, plane->rms);
  return DepthSample{depth, sigma_along_plane_normal / cos_incidence / ray.norm()};
}

std::optional<DepthSample> SweepDepth::at_stereo(const Eigen::Vector2d& pixel, const Eigen::Vector2d& normalized,
                                                 double stereo_depth, double fb) const {
  constexpr double kDisparityGate = 1.0;  // px: KITTI's disparity biases are a few tenths of a pixel
  const double disparity = fb / stereo_depth;
  return at(pixel, normalized, fb / (disparity + kDisparityGate),
            disparity > kDisparityGate ? fb / (disparity - kDisparityGate) : INFINITY);
}

}  // namespace lvio::stereo
