// Whether the local solve's cost depends on how long the run has been: a chain of keyframes, each with an
// IMU-like factor to its predecessor (all 5 state blocks of both, plus a shared gravity-like variable) and
// lidar-like point factors to its two predecessors, is grown to a given length; the benchmark then times one
// keyframe's step (add the keyframe and its factors, solve the window).
#include <benchmark/benchmark.h>
#include <ceres/autodiff_cost_function.h>

#include <Eigen/Geometry>

#include "lvio/factor_graph.hpp"

namespace {
using namespace lvio;

constexpr int kLidarFactorsPerKeyframe = 200;

// Relative motion of the IMU kind: positions, velocities and biases of i and j, against the prediction.
struct ImuLike {
  double dt;
  template <class T>
  bool operator()(const T* qi, const T* pi, const T* vi, const T* bai, const T* bgi, const T* qj, const T* pj,
                  const T* vj, const T* baj, const T* bgj, const T* g, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> Ri(qi), Rj(qj);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> Pi(pi), Pj(pj), Vi(vi), Vj(vj), G(g);
    const Eigen::Matrix<T, 3, 1> dp = Ri.conjugate() * (Pj - Pi - Vi * T(dt) - T(0.5 * dt * dt) * G);
    const Eigen::Matrix<T, 3, 1> dv = Ri.conjugate() * (Vj - Vi - T(dt) * G);
    const Eigen::Quaternion<T> dq = Ri.conjugate() * Rj;
    for (int k = 0; k < 3; ++k) {
      r[k] = dp[k] - T(dt) * T(k == 0 ? 1.0 : 0.0);
      r[3 + k] = dv[k];
      r[6 + k] = T(2) * dq.vec()[k];
      r[9 + k] = baj[k] - bai[k];
      r[12 + k] = bgj[k] - bgi[k];
    }
    return true;
  }
};

// A point of keyframe j on a plane of keyframe i: signed distance along the plane's normal.
struct PlaneLike {
  Eigen::Vector3d point_j, normal_i;
  double offset_i;
  template <class T>
  bool operator()(const T* qi, const T* pi, const T* qj, const T* pj, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> Ri(qi), Rj(qj);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> Pi(pi), Pj(pj);
    const Eigen::Matrix<T, 3, 1> in_i = Ri.conjugate() * (Rj * point_j.cast<T>() + Pj - Pi);
    r[0] = normal_i.cast<T>().dot(in_i) - T(offset_i);
    return true;
  }
};

class Chain {
 public:
  explicit Chain(int window) : graph_(settings(window)) {
    graph_.register_family("imu", {});
    FamilyOptions lidar;
    lidar.loss = RobustLoss::Huber;
    lidar.loss_scale = 0.1;
    graph_.register_family("lidar", lidar);
    gravity_ = graph_.add_variable("gravity", {0, 0, -9.81});
  }

  void step() {
    KeyframeState s;
    s.position = Eigen::Vector3d(static_cast<double>(ids_.size()), 0.01, 0);
    const KeyframeId id = graph_.add_keyframe(s);
    if (!ids_.empty()) add_imu(ids_.back(), id);
    for (std::size_t back = 1; back <= 2 && back <= ids_.size(); ++back) add_planes(ids_[ids_.size() - back], id);
    ids_.push_back(id);
    graph_.solve_local();
  }

  std::size_t factors() const { return graph_.factor_count(); }

 private:
  static SolverSettings settings(int window) {
    SolverSettings s;
    s.window_size = window;
    s.max_iterations = 3;
    return s;
  }
  void add_imu(KeyframeId i, KeyframeId j) {
    auto kf = [](KeyframeId k, StateBlock b) { return VariableRef::keyframe(k, b); };
    using SB = StateBlock;
    graph_.add_factor("imu",
                      std::make_shared<ceres::AutoDiffCostFunction<ImuLike, 15, 4, 3, 3, 3, 3, 4, 3, 3, 3, 3, 3>>(
                          new ImuLike{0.1}),
                      {kf(i, SB::Rotation), kf(i, SB::Position), kf(i, SB::Velocity), kf(i, SB::AccelBias),
                       kf(i, SB::GyroBias), kf(j, SB::Rotation), kf(j, SB::Position), kf(j, SB::Velocity),
                       kf(j, SB::AccelBias), kf(j, SB::GyroBias), VariableRef::variable(gravity_)});
  }
  void add_planes(KeyframeId i, KeyframeId j) {
    for (int n = 0; n < kLidarFactorsPerKeyframe / 2; ++n) {
      const double a = 0.07 * n;
      const Eigen::Vector3d normal(std::cos(a), std::sin(a), 0.3 * std::sin(3 * a));
      const Eigen::Vector3d point(5 * std::cos(a), 5 * std::sin(a), 0.2 * n / 100.0);
      graph_.add_factor(
          "lidar",
          std::make_shared<ceres::AutoDiffCostFunction<PlaneLike, 1, 4, 3, 4, 3>>(
              new PlaneLike{point, normal.normalized(), normal.normalized().dot(point)}),
          {VariableRef::keyframe(i, StateBlock::Rotation), VariableRef::keyframe(i, StateBlock::Position),
           VariableRef::keyframe(j, StateBlock::Rotation), VariableRef::keyframe(j, StateBlock::Position)});
    }
  }

  FactorGraph graph_;
  VariableId gravity_;
  std::vector<KeyframeId> ids_;
};

// range(0): keyframes already in the graph when timing starts.
void BM_LocalSolveAfterKeyframes(benchmark::State& state) {
  Chain chain(10);
  for (int k = 0; k < state.range(0); ++k) chain.step();
  for (auto _ : state) chain.step();
  state.SetLabel(std::to_string(chain.factors()) + " factors held, window 10");
}
BENCHMARK(BM_LocalSolveAfterKeyframes)->Arg(100)->Arg(4000)->Iterations(50)->Unit(benchmark::kMillisecond);

}  // namespace
