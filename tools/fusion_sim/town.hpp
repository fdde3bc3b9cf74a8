#pragma once
// The procedural town around the route: a street along the trajectory (asphalt, lane markings, curbs, paved
// sidewalks, grass beyond), building blocks with textured facades on both sides, trees, street lamps and signs,
// all from the seed. Scenario spans turn stretches texture-poor or into a lidar-degenerate corridor.
#include <functional>
#include <deque>
#include <memory>
#include <utility>
#include <vector>

#include "rig.hpp"
#include "scene.hpp"
#include "texture_library.hpp"
#include "trajectory.hpp"

namespace lvio::sim {

// Street cross-section, in metres of lateral offset from the vehicle's path (positive to the left).
struct StreetProfile {
  double road_right = -2.0;  // right curb
  double road_left = 5.0;    // left curb (the car keeps to the right lane)
  double centre_line = 1.5;  // dashed centre line
  double sidewalk = 3.0;     // sidewalk width beyond each curb
};

struct RoutePoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // body (IMU) position
  double heading = 0;                                 // rad
  double along = 0;                                   // arc length, m
  double t = 0;                                       // trajectory time, s
  double ground_z = 0;                                // ground height under the car, m
};

// The vehicle path as a polyline with a spatial hash, for "where is the street" queries.
class RouteIndex {
 public:
  RouteIndex() = default;
  explicit RouteIndex(std::vector<RoutePoint> points, double cell = 8.0);
  struct Nearest {
    bool valid = false;
    double distance = 0;  // m, unsigned
    double lateral = 0;   // m, positive to the left of the direction of travel
    double along = 0;     // arc length at the foot point
    double t = 0;         // trajectory time at the foot point
    double ground_z = 0;
    double heading = 0;
  };
  // Nearest point of the route within max_dist. With prefer_first > 0, the earliest pass whose distance is within
  // prefer_first of the nearest wins (so that markings follow one pass where the route revisits a street).
  Nearest nearest(const Eigen::Vector2d& q, double max_dist, double prefer_first = 0.0) const;
  // Smooth ground height: a Gaussian-weighted mean of the ground under nearby route points.
  double ground_height(const Eigen::Vector2d& q) const;
  // The route point at arc length s (linear interpolation).
  RoutePoint at_along(double s) const;
  const std::vector<RoutePoint>& points() const { return pts_; }
  double length() const { return pts_.empty() ? 0 : pts_.back().along; }

 private:
  std::vector<RoutePoint> pts_;
  double cell_ = 8.0;
  double x0_ = 0, y0_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> cells_;  // segment indices per cell
  static constexpr int kFine = 4;
  std::vector<std::vector<int>> fine_;  // the same on cells kFine times smaller, for the search
};

using Span = std::pair<double, double>;  // seconds from the sequence start, [first, second)

struct TownOptions {
  std::uint64_t seed = 1;
  double sequence_start = 0;           // trajectory time of the first frame, s
  std::vector<Span> texture_poor;      // spans of the route (sequence time) with flat grey surfaces
  std::vector<Span> lidar_degenerate;  // spans of the route with a featureless corridor instead of the town
  double ground_reach = 90.0;          // m from the route that the ground extends
  StreetProfile street;
  std::function<void(const char* stage)> progress;  // told as each stage of the build starts; may be empty
};

struct TownStats {
  int buildings = 0, trees = 0, lamps = 0, signs = 0, hedges = 0, corridor_walls = 0;
  int ground_tiles = 0, textured_ground_tiles = 0;
};

// Everything the sensors look at. Materials point into the textures, so a World never moves.
struct World {
  TextureLibrary lib;
  std::deque<Texture> tile_textures;
  std::deque<LazyTexture> lazy_tile_textures;  // the ground's street tiles
  RouteIndex route;
  Scene scene;
  TownStats stats;
  Eigen::Vector3d sun = Eigen::Vector3d(0.45, 0.55, 0.70).normalized();
  World() = default;
  World(const World&) = delete;
  World& operator=(const World&) = delete;
};

// Samples the trajectory between t_from and t_to into route points (about 1 m apart).
std::vector<RoutePoint> sample_route(const Trajectory& traj, const Rig& rig, double t_from, double t_to);

std::unique_ptr<World> build_town(const Trajectory& traj, const Rig& rig, double t_from, double t_to,
                                  const TownOptions& options);

// Ground: 4 m tiles following the ground height, with per-tile textures near the street (markings, curbs,
// sidewalks) and grass beyond. Defined in ground.cpp.
void add_ground(World& world, const TownOptions& options);

bool in_spans(const std::vector<Span>& spans, double sequence_time);
float face_shade(const Eigen::Vector3d& normal, const Eigen::Vector3d& sun);

}  // namespace lvio::sim
