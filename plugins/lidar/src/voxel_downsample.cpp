#include "voxel_downsample.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace lvio::lidar {

std::vector<Eigen::Vector3d> voxel_downsample(const RangeImage& image, const std::vector<std::int32_t>& cells,
                                              double leaf) {
  std::vector<Eigen::Vector3d> out;
  if (leaf <= 0 || cells.empty()) {
    out.reserve(cells.size());
    for (const std::int32_t c : cells) out.push_back(image.body[static_cast<std::size_t>(c)].cast<double>());
    return out;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
  in->reserve(cells.size());
  for (const std::int32_t c : cells) {
    const Eigen::Vector3f& p = image.body[static_cast<std::size_t>(c)];
    in->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  const float l = static_cast<float>(leaf);
  grid.setLeafSize(l, l, l);
  grid.setInputCloud(in);
  pcl::PointCloud<pcl::PointXYZ> filtered;
  grid.filter(filtered);
  out.reserve(filtered.size());
  for (const pcl::PointXYZ& p : filtered) out.emplace_back(p.x, p.y, p.z);
  return out;
}

}  // namespace lvio::lidar
