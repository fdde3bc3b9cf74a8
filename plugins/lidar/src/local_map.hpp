#pragma once
// The local map: the features of the last few lidar keyframes, each kept in its own body frame so that a window
// solve moving a keyframe moves its points with it. Queries go through a WorldMap: every keyframe's points put in
// the world at the poses of the moment, one k-d tree per feature kind.
#include <Eigen/Geometry>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "lvio/keyframe_state.hpp"
#include "point_to_plane_factor.hpp"
#include "scan_features.hpp"

namespace lvio::lidar {

enum class FeatureKind { Ground, Surface };

// A plane for one scan point, in the body frame of the map keyframe its nearest point came from.
struct PlaneMatch {
  KeyframeId map_keyframe = 0;
  Plane plane;                // in the map keyframe's body frame
  double point_distance = 0;  // the scan point's signed distance to it, m
  // With MatchOptions::fit_normal, the normal fitted to all the neighbours (the 3 and the checked ones), map
  // keyframe frame: smoother than the 3-point plane's, for judging which directions the surfaces constrain.
  Eigen::Vector3d surface_normal = Eigen::Vector3d::UnitZ();
};

struct MatchOptions {
  double max_neighbour_distance = 1.5;  // m: the 3 nearest map points must all be this close
  double min_corner_sine = 0.2;         // the 3 points' triangle must not be a sliver (sine of its smallest angle)
  int check_neighbours = 2;             // further nearest points that must lie on the plane, so it is a surface
  double max_plane_deviation = 0.2;     // m: how far those may be from the plane through the 3
  bool fit_normal = false;              // also fit PlaneMatch::surface_normal (costs an eigen-decomposition)
};

class WorldMap;

class LocalMap {
 public:
  explicit LocalMap(std::size_t capacity);
  // Adds a keyframe's features (body frame); the oldest keyframe leaves once there are more than `capacity`.
  void insert(KeyframeId id, const ScanFeatures& features);
  void replace(KeyframeId id, const ScanFeatures& features);  // no-op when the keyframe has left
  bool empty() const { return keyframes_.empty(); }
  std::size_t size() const { return keyframes_.size(); }  // sweeps held
  std::vector<KeyframeId> keyframes() const;  // oldest first
  std::size_t point_count(FeatureKind kind) const;
  // `T_world_map[k]` is the current pose of keyframes()[k].
  WorldMap in_world(const std::vector<Eigen::Isometry3d>& T_world_map) const;

 private:
  struct Keyframe {
    KeyframeId id;
    std::vector<Eigen::Vector3d> ground, surface;
  };
  std::size_t capacity_;
  std::deque<Keyframe> keyframes_;
};

// The local map frozen at one set of keyframe poses, for the many queries of one registration.
class WorldMap {
 public:
  ~WorldMap();
  WorldMap(WorldMap&&) noexcept;
  // The plane through the 3 nearest points of `kind`, expressed in the frame of the keyframe the nearest came from.
  std::optional<PlaneMatch> match(FeatureKind kind, const Eigen::Vector3d& point_world, const MatchOptions& options) const;
  // The pose the map was frozen at of one of its keyframes.
  const Eigen::Isometry3d& pose_of(KeyframeId id) const;

 private:
  friend class LocalMap;
  WorldMap();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lvio::lidar
