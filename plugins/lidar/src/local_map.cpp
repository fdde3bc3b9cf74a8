#include "local_map.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>

namespace lvio::lidar {
namespace {

struct KindTree {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  std::vector<KeyframeId> owner;  // per point
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
};

}  // namespace

struct WorldMap::Impl {
  std::array<KindTree, 2> trees;  // by FeatureKind
  std::map<KeyframeId, Eigen::Isometry3d> poses;
  const KindTree& of(FeatureKind k) const { return trees[k == FeatureKind::Ground ? 0 : 1]; }
};

LocalMap::LocalMap(std::size_t capacity) : capacity_(capacity) {
  if (capacity == 0) throw std::invalid_argument("LocalMap: capacity must be at least 1");
}

void LocalMap::insert(KeyframeId id, const ScanFeatures& features) {
  keyframes_.push_back({id, features.ground, features.surface});
  while (keyframes_.size() > capacity_) keyframes_.pop_front();
}

void LocalMap::replace(KeyframeId id, const ScanFeatures& features) {
  for (auto& k : keyframes_)
    if (k.id == id) {
      k.ground = features.ground;
      k.surface = features.surface;
    }
}

std::vector<KeyframeId> LocalMap::keyframes() const {
  std::vector<KeyframeId> ids;
  for (const auto& k : keyframes_) ids.push_back(k.id);
  return ids;
}

std::size_t LocalMap::point_count(FeatureKind kind) const {
  std::size_t n = 0;
  for (const auto& k : keyframes_) n += (kind == FeatureKind::Ground ? k.ground : k.surface).size();
  return n;
}

WorldMap LocalMap::in_world(const std::vector<Eigen::Isometry3d>& T_world_map) const {
  if (T_world_map.size() != keyframes_.size())
    throw std::invalid_argument("LocalMap::in_world: one pose per map keyframe expected");
  WorldMap w;
  for (std::size_t k = 0; k < keyframes_.size(); ++k) {
    const Keyframe& kf = keyframes_[k];
    w.impl_->poses[kf.id] = T_world_map[k];
    for (FeatureKind kind : {FeatureKind::Ground, FeatureKind::Surface}) {
      KindTree& t = w.impl_->trees[kind == FeatureKind::Ground ? 0 : 1];
      for (const auto& p : kind == FeatureKind::Ground ? kf.ground : kf.surface) {
        const Eigen::Vector3f q = (T_world_map[k] * p).cast<float>();
        t.cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
        t.owner.push_back(kf.id);
      }
    }
  }
  for (auto& t : w.impl_->trees)
    if (!t.cloud->empty()) t.tree.setInputCloud(t.cloud);
  return w;
}

WorldMap::WorldMap() : impl_(std::make_unique<Impl>()) {}
WorldMap::~WorldMap() = default;
WorldMap::WorldMap(WorldMap&&) noexcept = default;

const Eigen::Isometry3d& WorldMap::pose_of(KeyframeId id) const { return impl_->poses.at(id); }

std::optional<PlaneMatch> WorldMap::match(FeatureKind kind, const Eigen::Vector3d& point_world,
                                          const MatchOptions& options) const {
  const KindTree& t = impl_->of(kind);
  const int k_query = 3 + std::max(0, options.check_neighbours);
  if (static_cast<int>(t.cloud->size()) < k_query) return std::nullopt;
  // Thread-local scratch: a registration makes thousands of queries and the vectors would be reallocated each time.
  thread_local std::vector<int> index;
  thread_local std::vector<float> sq;
  const pcl::PointXYZ query(static_cast<float>(point_world.x()), static_cast<float>(point_world.y()),
                            static_cast<float>(point_world.z()));
  const double max_sq = options.max_neighbour_distance * options.max_neighbour_distance;
  if (t.tree.nearestKSearch(query, k_query, index, sq) < k_query || sq[2] > max_sq) return std::nullopt;
  const auto at = [&](int i) { return (*t.cloud)[static_cast<std::size_t>(index[static_cast<std::size_t>(i)])].getVector3fMap().cast<double>(); };
  const Eigen::Vector3d a = at(0), b = at(1), c = at(2);
  const Eigen::Vector3d e1 = b - a, e2 = c - a, e3 = c - b;
  const Eigen::Vector3d n = e1.cross(e2);
  // |e1 × e2| is twice the area; over the largest product of two edges it is the sine of the smallest angle,
  // small for a sliver or a needle, whose plane is ill-defined.
  const double longest = std::max({e1.norm() * e2.norm(), e1.norm() * e3.norm(), e2.norm() * e3.norm()});
  if (longest <= 0 || n.norm() / longest < options.min_corner_sine) return std::nullopt;
  Plane world{n.normalized(), 0};
  world.offset = -world.normal.dot(a);
  for (int i = 3; i < k_query; ++i)
    if (std::abs(world.distance(at(i))) > options.max_plane_deviation) return std::nullopt;

  PlaneMatch m;
  m.map_keyframe = t.owner[static_cast<std::size_t>(index[0])];
  const Eigen::Isometry3d& T = impl_->poses.at(m.map_keyframe);
  m.plane.normal = T.linear().transpose() * world.normal;
  m.plane.offset = world.offset + world.normal.dot(T.translation());
  m.point_distance = world.distance(point_world);
  if (!options.fit_normal) return m;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < k_query; ++i) mean += at(i) / k_query;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i = 0; i < k_query; ++i) cov += (at(i) - mean) * (at(i) - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  m.surface_normal = T.linear().transpose() * eig.eigenvectors().col(0);
  return m;
}

}  // namespace lvio::lidar
