// Core costs that every run pays: the sliding-window solve, and dispatching a measurement through the scheduler.
#include <benchmark/benchmark.h>
#include <ceres/autodiff_cost_function.h>

#include <deque>

#include "lvio/relative_pose_factor.hpp"
#include "lvio/host/scheduler.hpp"

namespace {
using namespace lvio;

struct PositionPrior {
  Eigen::Vector3d target;
  template <class T>
  bool operator()(const T* p, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = p[k] - T(target[k]);
    return true;
  }
};

// A chain of keyframes with relative pose and position factors, solved with `window` free keyframes.
void BM_LocalSolve(benchmark::State& state) {
  SolverSettings s;
  s.window_size = static_cast<int>(state.range(0));
  FactorGraph g(s);
  g.register_family("odometry", {});
  g.register_family("position", {});
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.translation() = Eigen::Vector3d(1, 0, 0);
  step.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  KeyframeId prev = 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 200; ++i) {
    KeyframeState k;
    k.set_pose(T);
    k.position += Eigen::Vector3d(0.1, -0.1, 0.05);  // start off the solution
    const auto id = g.add_keyframe(k);
    if (prev) {
      g.add_factor(
          "odometry", std::make_shared<RelativePoseFactor>(step, 0.05, 0.005),
          {VariableRef::keyframe(prev, StateBlock::Rotation), VariableRef::keyframe(prev, StateBlock::Position),
           VariableRef::keyframe(id, StateBlock::Rotation), VariableRef::keyframe(id, StateBlock::Position)});
    }
    g.add_factor("position",
                 std::make_shared<ceres::AutoDiffCostFunction<PositionPrior, 3, 3>>(new PositionPrior{T.translation()}),
                 {VariableRef::keyframe(id, StateBlock::Position)});
    prev = id;
    T = T * step;
  }
  g.solve_local();  // every keyframe solved once; from here on only the window is free
  for (auto _ : state) benchmark::DoNotOptimize(g.solve_local());
  state.SetLabel("200 keyframes, window " + std::to_string(state.range(0)));
}
BENCHMARK(BM_LocalSolve)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);

class CountingSource final : public Source {
 public:
  explicit CountingSource(int n) : n_(n) {}
  void configure(SourceContext&, const Params&) override {}
  MeasurementPtr next() override {
    if (i_ >= n_) return nullptr;
    return std::make_shared<Measurement>(Measurement{++i_ * 1000, "imu", ImuSample{}});
  }

 private:
  int n_, i_ = 0;
};

class Sink final : public Plugin {
 public:
  void configure(PluginContext& ctx, const Params&) override {
    ctx.subscribe("imu", [this](const Measurement& m) { sum_ += m.stamp; });
  }
  std::int64_t sum_ = 0;
};

// Source → merge → checks → dispatch → callback, per measurement.
void BM_Dispatch(benchmark::State& state) {
  const bool deterministic = state.range(0) != 0;
  constexpr int kMessages = 20000;
  for (auto _ : state) {
    FactorGraph g;
    SchedulerSettings s;
    s.deterministic = deterministic;
    Scheduler sched(g, s);
    PluginSpec spec;
    spec.channels = {{"imu", "imu", ""}};
    sched.add_source("src", std::make_shared<CountingSource>(kMessages), spec, {});
    sched.add_plugin("sink", std::make_shared<Sink>(), {}, {});
    benchmark::DoNotOptimize(sched.run());
  }
  state.SetItemsProcessed(state.iterations() * kMessages);
  state.SetLabel(deterministic ? "deterministic" : "threaded (--rate max)");
}
BENCHMARK(BM_Dispatch)->Arg(1)->Arg(0)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
