#pragma once
// Scan-to-map registration in the paper's two steps: ground points first move only roll, pitch and z, then plane
// points move only yaw, x and y. Gauss-Newton with Huber weights, re-associating every iteration. Directions the
// lidar cannot see (a corridor's axis) are found from the eigenvalues of the information and left where the
// prediction put them, rather than wandering with noise.
#include <Eigen/Geometry>
#include <vector>

#include "local_map.hpp"

namespace lvio::lidar {

struct RegistrationOptions {
  int iterations = 6;               // Gauss-Newton iterations per step
  int rounds = 2;                   // ground step then surface step, this many times
  double huber = 0.1;               // m: residuals beyond get weight huber/|r|
  double max_point_distance = 1.0;  // m: a point this far from its plane is an outlier
  double rotation_lever = 10.0;     // m: a rotation counts as the displacement it causes at this range
  double degeneracy_threshold = 0.001;  // information per match below which a direction is degenerate
  Eigen::Vector3d world_up = Eigen::Vector3d::UnitZ();  // unit; the two steps' axes are about it
  double coarse_below = 0.3;  // fewer plane points than this share matching at the prediction: a coarse pass first
  double coarse_scale = 4.0;  // its gates (neighbour and point distance, Huber) are this many times wider
  std::size_t max_ground_points = 250;   // scan points registered, spread evenly over the features
  std::size_t max_surface_points = 750;
  MatchOptions match;
};

// The rotation taking `up` to +z: into the level frame, where roll, pitch and z are the ground's axes.
inline Eigen::Matrix3d level_rotation(const Eigen::Vector3d& up) {
  return Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// At most `limit` elements of `v`, evenly spread over it (all of them when `limit` is 0).
template <class T>
std::vector<T> spread_evenly(const std::vector<T>& v, std::size_t limit) {
  if (v.size() <= limit || limit == 0) return v;
  std::vector<T> out;
  out.reserve(limit);
  for (std::size_t i = 0; i < limit; ++i) out.push_back(v[i * v.size() / limit]);
  return out;
}

struct Correspondence {
  FeatureKind kind = FeatureKind::Surface;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // in the scan's body frame
  PlaneMatch match;
};

struct RegistrationResult {
  Eigen::Isometry3d T_world_scan = Eigen::Isometry3d::Identity();
  std::vector<Correspondence> correspondences;  // at the final pose, outliers dropped
  std::size_t ground_matches = 0, surface_matches = 0;
  double rms = 0;  // m, of the correspondences' point-to-plane distances
  // Of the lidar information per match in world-frame (rotation · lever, translation) coordinates, ascending.
  Eigen::Matrix<double, 6, 1> eigenvalues = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> eigenvectors = Eigen::Matrix<double, 6, 6>::Identity();  // columns
  int degenerate_directions = 0;  // eigenvalues below the threshold
  // The translation information along the weaker horizontal direction over that along the stronger (about
  // options.world_up): near 0 in a corridor, whose walls fix the position across it and nothing along it,
  // however many matches there are.
  double horizontal_ratio = 1;
  bool coarse = false;            // the prediction was far off: a coarse pass ran first
};

// `T_world_map[k]` is the current pose of map.keyframes()[k]; `initial` the predicted scan pose.
RegistrationResult register_scan(const ScanFeatures& scan, const LocalMap& map,
                                 const std::vector<Eigen::Isometry3d>& T_world_map, const Eigen::Isometry3d& initial,
                                 const RegistrationOptions& options);

// The same information analysis for any set of correspondences at a pose (the plugin re-runs it on the window's
// factors). Returns the number of degenerate directions and fills eigenvalues/eigenvectors (and the
// RegistrationResult::horizontal_ratio when asked).
int analyse_degeneracy(const std::vector<Correspondence>& correspondences, const LocalMap& map,
                       const std::vector<Eigen::Isometry3d>& T_world_map, const Eigen::Isometry3d& T_world_scan,
                       const RegistrationOptions& options, Eigen::Matrix<double, 6, 1>& eigenvalues,
                       Eigen::Matrix<double, 6, 6>& eigenvectors, double* horizontal_ratio = nullptr);

// Per correspondence of `reg`, the share of its information that lies along reg's degenerate directions, in
// [0, 1]; all zero when the registration is well conditioned.
std::vector<double> degenerate_shares(const RegistrationResult& reg, const LocalMap& map,
                                      const std::vector<Eigen::Isometry3d>& T_world_map,
                                      const RegistrationOptions& options);

}  // namespace lvio::lidar
