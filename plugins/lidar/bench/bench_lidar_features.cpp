// extract_features per real KITTI raw drive_0013 sweep (HDL-64E, ~120k returns), in the IMU body frame, with a
// constant-velocity sweep motion so the deskew runs. Data: $LVIO_DATA_DIR or ../shared/data.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "kitti_scans.hpp"
#include "scan_features.hpp"

namespace {

const lvio::lidar::test::KittiScans& scans() {
  static const lvio::lidar::test::KittiScans s = std::filesystem::exists(lvio::lidar::test::drive_0013_dir())
                                                     ? lvio::lidar::test::load_kitti_scans(lvio::lidar::test::drive_0013_dir(), 20)
                                                     : lvio::lidar::test::KittiScans{};
  return s;
}

void BM_ExtractFeatures(benchmark::State& state) {
  const auto& s = scans();
  if (s.clouds.empty()) {
    state.SkipWithError(("no KITTI raw drive_0013 scans at " + lvio::lidar::test::drive_0013_dir()).c_str());
    return;
  }
  const lvio::lidar::SweepMotion motion = [](double dt) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = 8 * dt;
    return T;
  };
  std::size_t i = 0, points = 0, surface = 0, ground = 0;
  for (auto _ : state) {
    const auto& cloud = s.clouds[i++ % s.clouds.size()];
    const auto f = lvio::lidar::extract_features(cloud, s.T_body_velo, 0.0, motion, {}, {});
    benchmark::DoNotOptimize(f.surface.data());
    points += f.input_points;
    surface += f.surface.size();
    ground += f.ground.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["points"] = static_cast<double>(points) / n;
  state.counters["surface"] = static_cast<double>(surface) / n;
  state.counters["ground"] = static_cast<double>(ground) / n;
}
BENCHMARK(BM_ExtractFeatures)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
