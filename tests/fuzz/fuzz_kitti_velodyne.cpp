// KITTI Velodyne .bin scans (float32 x, y, z, reflectance), read and turned into the cloud the source emits, with
// and without the sweep's timing. Accepted points are finite, keep their count, and get a ring and a time offset
// within the sweep.
#include <cmath>

#include "fuzz_support.hpp"
#include "lvio/kitti_raw/velodyne.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = lvio::fuzz::ScratchDir::get();
  const std::string path = dir.write("0000000000.bin", std::string(reinterpret_cast<const char*>(data), size));
  LVIO_FUZZ_EXPECT_NAMED({path}, {
    std::string error;
    std::size_t dropped = 0;
    auto points = lvio::kitti_raw::read_velodyne_file(path, error, dropped);
    if (!points) {
      LVIO_FUZZ_CHECK(error.find(path) != std::string::npos);
      return 0;
    }
    for (const lvio::LidarPoint& p : *points)
      LVIO_FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.intensity));
    const std::size_t n = points->size();
    const lvio::kitti_raw::SweepTiming sweep{-0.05, 0.05};
    const lvio::PointCloud timed = lvio::kitti_raw::make_cloud(*points, sweep);
    const lvio::PointCloud plain = lvio::kitti_raw::make_cloud(std::move(*points), std::nullopt);
    LVIO_FUZZ_CHECK(timed.points.size() == n && plain.points.size() == n);
    for (const lvio::LidarPoint& p : timed.points) {
      LVIO_FUZZ_CHECK(p.time_offset >= static_cast<float>(sweep.start) && p.time_offset <= static_cast<float>(sweep.end));
      LVIO_FUZZ_CHECK(p.ring >= 0 && p.ring < lvio::kitti_raw::RingModel{}.rows);
    }
  });
  return 0;
}
