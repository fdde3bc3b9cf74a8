#pragma once
// A ray-cast scan of a small scene (flat ground, a wall, a box turned 45° so that one vertical edge faces the
// lidar), one ray per range-image cell of the model, for tests that need to know where every return belongs.
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include "lvio/measurement.hpp"
#include "scan_features.hpp"

namespace lvio::lidar::test {

struct Scene {
  // Everything in the reference body frame.
  bool ground = true;
  double ground_z = -1.73;
  bool wall = true;
  double wall_x = 12;           // the plane x = wall_x, facing the lidar
  double wall_half_width = 15;  // |y| ≤ this
  double wall_top = 6;
  bool box = true;
  Eigen::Vector2d box_centre{0, -10};  // rotated 45° about z: its nearest edge is at (0, −10 + √2·half)
  double box_half = 2, box_height = 2.5;

  Eigen::Vector2d box_edge() const { return box_centre + Eigen::Vector2d(0, std::sqrt(2.0) * box_half); }
};

constexpr double kPi = 3.14159265358979323846;

// Distance along the ray (origin o, unit direction d, body frame) to the first surface, if any.
inline std::optional<double> cast(const Scene& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  if (s.ground && d.z() < 0) best = std::min(best, (s.ground_z - o.z()) / d.z());
  if (s.wall && d.x() > 0) {
    const double t = (s.wall_x - o.x()) / d.x();
    const Eigen::Vector3d p = o + t * d;
    if (t > 0 && std::abs(p.y()) <= s.wall_half_width && p.z() >= s.ground_z && p.z() <= s.wall_top)
      best = std::min(best, t);
  }
  if (s.box) {  // slabs in the box's own frame
    const Eigen::Matrix3d R = Eigen::AngleAxisd(-kPi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d lo(-s.box_half, -s.box_half, s.ground_z),
        hi(s.box_half, s.box_half, s.ground_z + s.box_height);
    const Eigen::Vector3d ob = R * (o - Eigen::Vector3d(s.box_centre.x(), s.box_centre.y(), 0)), db = R * d;
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      if (std::abs(db[i]) < 1e-12) {
        if (ob[i] < lo[i] || ob[i] > hi[i]) t0 = t1 + 1;
        continue;
      }
      double a = (lo[i] - ob[i]) / db[i], b = (hi[i] - ob[i]) / db[i];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    if (t0 <= t1 && t0 > 0) best = std::min(best, t0);
  }
  if (!std::isfinite(best) || best <= 0) return std::nullopt;
  return best;
}

// T_ref_sensor(t): the sensor's pose in the reference body frame when it fires at time t (s after the reference).
using SensorPose = std::function<Eigen::Isometry3d(double)>;

// One ray per cell centre; ring = row. The lidar spins with the azimuth increasing over a 0.1 s sweep that
// starts at azimuth −π; `time_offset` is relative to the cloud's stamp, which is `stamp_offset` after the start.
inline PointCloud render(const Scene& scene, const ScanModel& model, const SensorPose& pose,
                         double stamp_offset = 0.05) {
  PointCloud cloud;
  cloud.has_ring = cloud.has_time = true;
  for (int row = 0; row < model.rows; ++row) {
    const double e = (model.bottom_angle_deg + row * model.vertical_resolution_deg) * kPi / 180;
    for (int col = 0; col < model.columns; ++col) {
      const double a = -kPi + (col + 0.5) * 2 * kPi / model.columns;
      const double t = (a + kPi) / (2 * kPi) * 0.1;  // since the sweep started
      const Eigen::Isometry3d T = pose(t);
      const Eigen::Vector3d d_s(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      const auto s = cast(scene, T.translation(), T.linear() * d_s);
      if (!s) continue;
      const Eigen::Vector3d p = *s * d_s;  // the return in the sensor frame
      LidarPoint lp;
      lp.x = static_cast<float>(p.x());
      lp.y = static_cast<float>(p.y());
      lp.z = static_cast<float>(p.z());
      lp.ring = static_cast<std::int16_t>(row);
      lp.time_offset = static_cast<float>(t - stamp_offset);
      cloud.points.push_back(lp);
    }
  }
  return cloud;
}

inline SensorPose fixed(const Eigen::Isometry3d& T) {
  return [T](double) { return T; };
}

}  // namespace lvio::lidar::test
