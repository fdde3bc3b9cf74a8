// The global pose-graph solve: n keyframes driving laps of a 200-keyframe circuit with drifting odometry, 50 loop
// constraints between laps, the first keyframe fixed. Every iteration restores the drifted poses (untimed) and
// solves from there. The autodiff variant runs the same residual through ceres::AutoDiffCostFunction, to show
// what the analytic Jacobians buy.
#include <benchmark/benchmark.h>
#include <ceres/autodiff_cost_function.h>

#include <random>

#include "lvio/pose_graph.hpp"

namespace {
using namespace lvio;

constexpr int kLap = 200;  // keyframes per lap of the circuit
constexpr int kLoops = 50;
constexpr double kSigmaT = 0.02, kSigmaR = 0.002, kYawBias = 1e-4;  // odometry noise (m, rad), drift (rad/step)

Eigen::Isometry3d pose(const Eigen::Vector3d& rotation_vector, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const double a = rotation_vector.norm();
  if (a > 0) T.linear() = Eigen::AngleAxisd(a, rotation_vector / a).toRotationMatrix();
  T.translation() = t;
  return T;
}

struct Circuit {
  std::vector<Eigen::Isometry3d> truth, odometry, dead_reckoned;
};

Circuit make_circuit(int n) {
  Circuit c;
  std::mt19937 rng(42);
  std::normal_distribution<double> g;
  auto noise = [&](double s) -> Eigen::Vector3d { return Eigen::Vector3d(g(rng), g(rng), g(rng)) * s; };
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / kLap;
    c.truth.push_back(pose({0, 0, a + M_PI / 2}, {30 * std::cos(a), 30 * std::sin(a), 2 * std::sin(3 * a)}));
  }
  c.dead_reckoned.push_back(c.truth[0]);
  for (int i = 0; i + 1 < n; ++i) {
    c.odometry.push_back(c.truth[i].inverse() * c.truth[i + 1] *
                         pose(noise(kSigmaR) + Eigen::Vector3d(0, 0, kYawBias), noise(kSigmaT)));
    c.dead_reckoned.push_back(c.dead_reckoned.back() * c.odometry.back());
  }
  return c;
}

// The relative pose residual of lvio/relative_pose_factor.hpp with a diagonal L, for autodiff.
struct AutoDiffRelativePose {
  Eigen::Isometry3d measured;
  double sigma_t, sigma_r;
  template <class T>
  bool operator()(const T* qa_, const T* pa_, const T* qb_, const T* pb_, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qa(qa_), qb(qb_);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pa(pa_), pb(pb_);
    const Eigen::Quaternion<T> q_ab = Eigen::Quaterniond(measured.rotation()).cast<T>();
    const Eigen::Matrix<T, 3, 1> dp = qa.conjugate() * (pb - pa) - measured.translation().cast<T>();
    const Eigen::Matrix<T, 3, 1> dr = rotation_log(Eigen::Quaternion<T>(q_ab.conjugate() * qa.conjugate() * qb));
    for (int k = 0; k < 3; ++k) {
      r[k] = dp[k] / T(sigma_t);
      r[3 + k] = dr[k] / T(sigma_r);
    }
    return true;
  }
};

void add_constraint(PoseGraph& g, const std::string& family, int a, int b, const Eigen::Isometry3d& T_a_b,
                    double sigma_t, double sigma_r, bool autodiff) {
  if (!autodiff) {
    const Matrix6d L = RelativePoseFactor::diagonal_sqrt_information(sigma_t, sigma_r);
    g.add_relative(family, a, b, T_a_b, L.transpose() * L);
    return;
  }
  using Cost = ceres::AutoDiffCostFunction<AutoDiffRelativePose, 6, 4, 3, 4, 3>;
  const auto ka = static_cast<KeyframeId>(a), kb = static_cast<KeyframeId>(b);
  g.add_factor(family, std::make_shared<Cost>(new AutoDiffRelativePose{T_a_b, sigma_t, sigma_r}),
               {VariableRef::keyframe(ka, StateBlock::Rotation), VariableRef::keyframe(ka, StateBlock::Position),
                VariableRef::keyframe(kb, StateBlock::Rotation), VariableRef::keyframe(kb, StateBlock::Position)});
}

double ate(const PoseGraph& g, const Circuit& c) {
  double sum = 0;
  for (std::size_t i = 0; i < c.truth.size(); ++i)
    sum += (g.pose(i)->translation() - c.truth[i].translation()).squaredNorm();
  return std::sqrt(sum / static_cast<double>(c.truth.size()));
}

void solve_circuit(benchmark::State& state, bool autodiff) {
  const int n = static_cast<int>(state.range(0));
  const Circuit c = make_circuit(n);
  PoseGraph g;
  g.register_family("odometry", {});
  g.register_family("loop", {});
  for (int i = 0; i < n; ++i) g.add_node(i, i, c.dead_reckoned[i]);
  g.set_fixed(0, true);
  for (int i = 0; i + 1 < n; ++i) add_constraint(g, "odometry", i, i + 1, c.odometry[i], kSigmaT, kSigmaR, autodiff);
  std::mt19937 rng(7);
  // Each loop ties a keyframe to where the circuit passes again one, two or three laps later.
  std::uniform_int_distribution<int> node(0, n - 3 * kLap - 1);
  for (int k = 0; k < kLoops; ++k) {
    const int a = node(rng), b = a + kLap * (1 + k % 3);
    add_constraint(g, "loop", a, b, c.truth[a].inverse() * c.truth[b], 0.05, 0.005, autodiff);
  }
  const double drifted = ate(g, c);
  PoseGraph::Result r;
  for (auto _ : state) {
    state.PauseTiming();
    for (int i = 1; i < n; ++i) g.set_pose(i, c.dead_reckoned[i]);
    state.ResumeTiming();
    r = g.solve();
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = r.iterations;
  state.counters["ate_before_m"] = drifted;
  state.counters["ate_after_m"] = ate(g, c);
  state.SetLabel(std::to_string(n) + " keyframes, " + std::to_string(kLoops) + " loops" +
                 (r.converged ? "" : ", not converged"));
}

void BM_PoseGraphSolve(benchmark::State& state) { solve_circuit(state, false); }
void BM_PoseGraphSolveAutoDiff(benchmark::State& state) { solve_circuit(state, true); }
BENCHMARK(BM_PoseGraphSolve)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PoseGraphSolveAutoDiff)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
