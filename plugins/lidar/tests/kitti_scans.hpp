#pragma once
// Real HDL-64E sweeps of a KITTI raw drive with their per-point ring and time (as the kitti_raw source publishes
// them) and the lidar's pose in the body (IMU) frame, for the tests and the benchmark.
#include <Eigen/Geometry>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "lvio/diagnostics.hpp"
#include "lvio/kitti_raw/calibration.hpp"
#include "lvio/kitti_raw/drive.hpp"
#include "lvio/kitti_raw/timestamps.hpp"
#include "lvio/kitti_raw/velodyne.hpp"

namespace lvio::lidar::test {

struct KittiScans {
  Eigen::Isometry3d T_body_velo = Eigen::Isometry3d::Identity();
  std::vector<PointCloud> clouds;
};

// The drive_0013 excerpt of $LVIO_DATA_DIR, else of ../shared/data from the project root (benchmarks; the tests
// use lvio_test/data.hpp, which also skips them when it is absent).
inline std::string drive_0013_dir() {
  const char* env = std::getenv("LVIO_DATA_DIR");
  const std::filesystem::path data =
      env ? std::filesystem::path(env) : std::filesystem::path(LVIO_SOURCE_DIR) / ".." / "shared" / "data";
  return (data / "kitti_raw/2011_09_26/2011_09_26_drive_0013_sync").lexically_normal().string();
}

// The first `max` sweeps of the drive folder (its parent holds the calibration files).
inline KittiScans load_kitti_scans(const std::string& drive_dir, std::size_t max) {
  TimingTable timings;
  WarningLog warnings;
  Diagnostics diag("kitti_scans", timings, warnings);
  const kitti_raw::Drive drive = kitti_raw::scan_drive(drive_dir, "auto", diag);
  const std::string day = std::filesystem::path(drive_dir).lexically_normal().parent_path().string();
  KittiScans out;
  out.T_body_velo = kitti_raw::T_imu_velo(kitti_raw::read_calibration(kitti_raw::CalibFiles::in(day)));
  if (!drive.velodyne) return out;
  const auto& v = *drive.velodyne;
  for (std::size_t i = 0; i < v.frames.size() && out.clouds.size() < max; ++i) {
    std::string error;
    std::size_t dropped = 0;
    auto points = kitti_raw::read_velodyne_file(
        kitti_raw::frame_file(drive_dir + "/velodyne_points", v.frames.index[i], ".bin"), error, dropped);
    if (points) out.clouds.push_back(kitti_raw::make_cloud(std::move(*points), v.sweep[i]));
  }
  return out;
}

}  // namespace lvio::lidar::test
