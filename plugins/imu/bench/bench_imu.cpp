// Preintegration cost: one sample pushed (mid-point step + 15×15 covariance and Jacobian update), and one
// re-integration of a 10-sample interval (a 100 Hz keyframe interval of 0.1 s) about a new bias.
#include <benchmark/benchmark.h>

#include <random>

#include "preintegration.hpp"

namespace {
using namespace lvio::imu;

Eigen::Vector3d noise(std::mt19937_64& rng, double s) {
  std::normal_distribution<double> n(0, s);
  return {n(rng), n(rng), n(rng)};
}

void BM_PreintegratePerSample(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> samples;
  for (int k = 0; k < 1000; ++k) samples.push_back({Eigen::Vector3d(0.2, 0.1, 9.8) + noise(rng, 0.5), noise(rng, 0.3)});
  const NoiseDensities n;
  for (auto _ : state) {
    Preintegration p(samples[0].first, samples[0].second, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), n);
    for (std::size_t k = 1; k < samples.size(); ++k) p.push(0.005, samples[k].first, samples[k].second);
    benchmark::DoNotOptimize(p.covariance().data());
  }
  state.SetItemsProcessed(state.iterations() * 999);
  state.SetLabel("items = samples");
}
BENCHMARK(BM_PreintegratePerSample)->Unit(benchmark::kMicrosecond);

void BM_Repropagate10Samples(benchmark::State& state) {
  std::mt19937_64 rng(2);
  const NoiseDensities n;
  Preintegration p(Eigen::Vector3d(0.2, 0.1, 9.8), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                   Eigen::Vector3d::Zero(), n);
  for (int k = 0; k < 10; ++k) p.push(0.01, Eigen::Vector3d(0.2, 0.1, 9.8) + noise(rng, 0.5), noise(rng, 0.3));
  const Eigen::Vector3d ba(0.05, -0.02, 0.1), bg(0.01, 0.0, -0.01);
  for (auto _ : state) {
    p.repropagate(ba, bg);
    benchmark::DoNotOptimize(p.covariance().data());
  }
}
BENCHMARK(BM_Repropagate10Samples)->Unit(benchmark::kMicrosecond);

}  // namespace
