// register_scan per real KITTI raw drive_0013 sweep against a local map of the 3 sweeps before it, as the plugin
// runs it (default options, constant-velocity start). Features are extracted before timing. Data: $LVIO_DATA_DIR or
// ../shared/data.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "kitti_scans.hpp"
#include "scan_registration.hpp"

namespace {

struct Sequence {
  std::vector<lvio::lidar::ScanFeatures> features;
  std::vector<Eigen::Isometry3d> poses;  // each sweep registered to the ones before it
};

const Sequence& sequence() {
  static const Sequence seq = [] {
    Sequence s;
    if (!std::filesystem::exists(lvio::lidar::test::drive_0013_dir())) return s;
    const auto scans = lvio::lidar::test::load_kitti_scans(lvio::lidar::test::drive_0013_dir(), 24);
    for (const auto& c : scans.clouds)
      s.features.push_back(lvio::lidar::extract_features(c, scans.T_body_velo, 0, {}, {}, {}));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity(), step = Eigen::Isometry3d::Identity();
    step.translation().x() = 1.1;
    for (std::size_t i = 0; i < s.features.size(); ++i) {
      if (i > 0) {
        lvio::lidar::LocalMap map(3);
        std::vector<Eigen::Isometry3d> poses;
        for (std::size_t k = i >= 3 ? i - 3 : 0; k < i; ++k) {
          map.insert(k + 1, s.features[k]);
          poses.push_back(s.poses[k]);
        }
        T = lvio::lidar::register_scan(s.features[i], map, poses, T * step, {}).T_world_scan;
        if (i >= 2) step = s.poses[i - 1].inverse() * T;
      }
      s.poses.push_back(T);
    }
    return s;
  }();
  return seq;
}

void BM_RegisterScan(benchmark::State& state) {
  const Sequence& s = sequence();
  if (s.features.size() < 4) {
    state.SkipWithError(("no KITTI raw drive_0013 scans at " + lvio::lidar::test::drive_0013_dir()).c_str());
    return;
  }
  std::size_t i = 3, matches = 0;
  for (auto _ : state) {
    state.PauseTiming();
    lvio::lidar::LocalMap map(3);
    std::vector<Eigen::Isometry3d> poses;
    for (std::size_t k = i - 3; k < i; ++k) {
      map.insert(k + 1, s.features[k]);
      poses.push_back(s.poses[k]);
    }
    // Constant velocity from the two sweeps before.
    const Eigen::Isometry3d start = s.poses[i - 1] * (s.poses[i - 2].inverse() * s.poses[i - 1]);
    state.ResumeTiming();
    const auto r = lvio::lidar::register_scan(s.features[i], map, poses, start, {});
    benchmark::DoNotOptimize(r.T_world_scan);
    matches += r.correspondences.size();
    i = i + 1 < s.features.size() ? i + 1 : 3;
  }
  state.counters["matches"] = benchmark::Counter(static_cast<double>(matches) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_RegisterScan)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
