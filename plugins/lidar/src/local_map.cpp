#include "local_map.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <array>
#include <limits>
#include <stdexcept>

namespace lvio::lidar {
namespace {

struct FeatureTree {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;

  void build(const std::vector<Eigen::Vector3d>& points) {
    cloud->reserve(points.size());
    for (const auto& p : points)
      cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
    if (!cloud->empty()) tree.setInputCloud(cloud);
  }
};

}  // namespace

struct LocalMap::Keyframe {
  KeyframeId id = 0;
  FeatureTree ground, surface;
  const FeatureTree& of(FeatureKind k) const { return k == FeatureKind::Ground ? ground : surface; }
};

LocalMap::LocalMap(std::size_t capacity) : capacity_(capacity) {
  if (capacity == 0) throw std::invalid_argument("LocalMap: capacity must be at least 1");
}
LocalMap::~LocalMap() = default;
LocalMap::LocalMap(LocalMap&&) noexcept = default;
LocalMap& LocalMap::operator=(LocalMap&&) noexcept = default;

void LocalMap::insert(KeyframeId id, const ScanFeatures& features) {
  auto kf = std::make_unique<Keyframe>();
  kf->id = id;
  kf->ground.build(features.ground);
  kf->surface.build(features.surface);
  keyframes_.push_back(std::move(kf));
  while (keyframes_.size() > capacity_) keyframes_.pop_front();
}

bool LocalMap::empty() const { return keyframes_.empty(); }

std::vector<KeyframeId> LocalMap::keyframes() const {
  std::vector<KeyframeId> ids;
  for (const auto& k : keyframes_) ids.push_back(k->id);
  return ids;
}

std::size_t LocalMap::point_count(FeatureKind kind) const {
  std::size_t n = 0;
  for (const auto& k : keyframes_) n += k->of(kind).cloud->size();
  return n;
}

std::optional<PlaneMatch> LocalMap::match(FeatureKind kind, const Eigen::Vector3d& point_world,
                                          const std::vector<Eigen::Isometry3d>& T_world_map,
                                          const MatchOptions& options) const {
  if (T_world_map.size() != keyframes_.size())
    throw std::invalid_argument("LocalMap::match: one pose per map keyframe expected");
  const double max_sq = options.max_neighbour_distance * options.max_neighbour_distance;
  std::optional<PlaneMatch> best;
  double best_spread = std::numeric_limits<double>::infinity();
  const int k_query = 3 + std::max(0, options.check_neighbours);
  std::vector<int> index(static_cast<std::size_t>(k_query));
  std::vector<float> sq(static_cast<std::size_t>(k_query));
  for (std::size_t k = 0; k < keyframes_.size(); ++k) {
    const FeatureTree& t = keyframes_[k]->of(kind);
    if (t.cloud->size() < 3) continue;
    const Eigen::Vector3d q = T_world_map[k].inverse() * point_world;
    const pcl::PointXYZ query(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
    if (t.tree.nearestKSearch(query, k_query, index, sq) < k_query || sq[2] > max_sq) continue;
    const double spread = static_cast<double>(sq[0]) + sq[1] + sq[2];
    if (spread >= best_spread) continue;
    std::array<Eigen::Vector3d, 3> v;
    for (int i = 0; i < 3; ++i) v[i] = (*t.cloud)[static_cast<std::size_t>(index[i])].getVector3fMap().cast<double>();
    const Eigen::Vector3d e1 = v[1] - v[0], e2 = v[2] - v[0], e3 = v[2] - v[1];
    const Eigen::Vector3d n = e1.cross(e2);
    // |e1 × e2| is twice the area; over the largest product of two edges it is the sine of the smallest angle,
    // small for a sliver or a needle, whose plane is ill-defined.
    const double longest = std::max({e1.norm() * e2.norm(), e1.norm() * e3.norm(), e2.norm() * e3.norm()});
    if (longest <= 0 || n.norm() / longest < options.min_corner_sine) continue;
    PlaneMatch m;
    m.map_keyframe = keyframes_[k]->id;
    m.plane.normal = n.normalized();
    m.plane.offset = -m.plane.normal.dot(v[0]);
    bool flat = true;
    for (int i = 3; i < k_query && flat; ++i)
      flat = std::abs(m.plane.distance((*t.cloud)[static_cast<std::size_t>(index[static_cast<std::size_t>(i)])]
                                           .getVector3fMap()
                                           .cast<double>())) <= options.max_plane_deviation;
    if (!flat) continue;
    m.point_distance = m.plane.distance(q);
    best = m;
    best_spread = spread;
  }
  return best;
}

}  // namespace lvio::lidar
