#pragma once
// The local map: the features of the last few lidar keyframes, each kept in its own body frame with its own
// k-d trees, so a window solve that moves a keyframe never forces a rebuild; queries bring the point into each
// keyframe's frame instead.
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

// A plane for one scan point, in the body frame of the map keyframe its three points came from.
struct PlaneMatch {
  KeyframeId map_keyframe = 0;
  Plane plane;              // in the map keyframe's body frame
  double point_distance = 0;  // the scan point's signed distance to it, m
};

struct MatchOptions {
  double max_neighbour_distance = 1.5;  // m: the 3 nearest map points must all be this close
  double min_corner_sine = 0.2;         // the 3 points' triangle must not be a sliver (sine of its smallest angle)
  int check_neighbours = 2;             // further nearest points that must lie on the plane, so it is a surface
  double max_plane_deviation = 0.05;    // m: how far those may be from the plane through the 3
};

class LocalMap {
 public:
  explicit LocalMap(std::size_t capacity);
  ~LocalMap();
  LocalMap(LocalMap&&) noexcept;
  LocalMap& operator=(LocalMap&&) noexcept;

  // Adds a keyframe's features (body frame); the oldest keyframe leaves once there are more than `capacity`.
  void insert(KeyframeId id, const ScanFeatures& features);
  bool empty() const;
  std::vector<KeyframeId> keyframes() const;  // oldest first
  std::size_t point_count(FeatureKind kind) const;

  // `T_world_map[k]` is the current pose of keyframes()[k]. Among the keyframes, takes the one whose 3 nearest
  // points of `kind` are nearest to `point_world`, and the plane through them.
  std::optional<PlaneMatch> match(FeatureKind kind, const Eigen::Vector3d& point_world,
                                  const std::vector<Eigen::Isometry3d>& T_world_map, const MatchOptions& options) const;

 private:
  struct Keyframe;
  std::size_t capacity_;
  std::deque<std::unique_ptr<Keyframe>> keyframes_;
};

}  // namespace lvio::lidar
