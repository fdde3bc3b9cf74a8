// The plugin through the scheduler: a test source plays synthetic IMU samples and true poses, a test plugin makes
// a keyframe per pose (with a tight pose prior, standing in for vision) and asks for the IMU's pose prediction.
// An IMU gap must withdraw the prediction, leave no factor across it, and lead to a second initialization.
#include <gtest/gtest.h>

#include <ceres/autodiff_cost_function.h>

#include "lvio/host/config.hpp"
#include "lvio/host/plugin_loader.hpp"
#include "lvio/host/scheduler.hpp"
#include "lvio/so3.hpp"
#include "synthetic_imu.hpp"

namespace {
using namespace lvio;
using lvio::imu::test::SyntheticMotion;

constexpr Timestamp kOffset = 1'000'000'000'000;  // stamps start at 1000 s

struct PosePrior {
  Eigen::Quaterniond q;
  Eigen::Vector3d p;
  template <class T>
  bool operator()(const T* qx, const T* px, T* r) const {
    const Eigen::Quaternion<T> e = q.cast<T>().conjugate() * Eigen::Map<const Eigen::Quaternion<T>>(qx);
    const Eigen::Matrix<T, 3, 1> dr = rotation_log(e);
    for (int k = 0; k < 3; ++k) r[k] = dr[k] / T(1e-3), r[3 + k] = (px[k] - T(p[k])) / T(1e-3);
    return true;
  }
};

class PlaySource final : public Source {
 public:
  PlaySource(const SyntheticMotion& m, double duration, double gap_from, double gap_to) {
    for (const auto& s : m.samples(0, duration, 9, kOffset)) {
      const double t = to_seconds(s.t - kOffset);
      if (t > gap_from && t < gap_to) continue;
      items_.push_back(std::make_shared<Measurement>(Measurement{s.t, "imu", ImuSample{s.acc, s.gyr}}));
      if (std::abs(t * 10 - std::round(t * 10)) < 1e-6) {  // poses at 10 Hz, after the IMU sample of that stamp
        const auto kf = m.keyframe(t, kOffset);
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = kf.q.toRotationMatrix();
        T.translation() = kf.p;
        items_.push_back(std::make_shared<Measurement>(Measurement{s.t, "pose", CustomData{"test.pose", T}}));
      }
    }
    if (gap_to < duration)  // the keyframes go on during the IMU gap
      for (double t = std::floor(gap_from * 10 + 1e-6) / 10 + 0.1; t < gap_to - 1e-9; t += 0.1) {
        const auto kf = m.keyframe(t, kOffset);
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = kf.q.toRotationMatrix();
        T.translation() = kf.p;
        items_.push_back(std::make_shared<Measurement>(Measurement{kf.stamp, "pose", CustomData{"test.pose", T}}));
      }
    std::stable_sort(items_.begin(), items_.end(), [](const auto& a, const auto& b) { return a->stamp < b->stamp; });
  }
  void configure(SourceContext&, const Params&) override {}
  MeasurementPtr next() override { return next_ < items_.size() ? items_[next_++] : nullptr; }

 private:
  std::vector<MeasurementPtr> items_;
  std::size_t next_ = 0;
};

struct Frame {
  Timestamp stamp;
  std::optional<Eigen::Isometry3d> predicted;
  Eigen::Isometry3d truth;
};

class Keyframer final : public Plugin {
 public:
  explicit Keyframer(std::vector<Frame>& frames) : frames_(frames) {}
  void configure(PluginContext& ctx, const Params&) override {
    ctx_ = &ctx;
    ctx.register_family("pose", {});
    ctx.subscribe("pose", [this](const Measurement& m) {
      const auto T = std::any_cast<Eigen::Isometry3d>(std::get<CustomData>(m.payload).value);
      frames_.push_back({m.stamp, ctx_->predict_pose(m.stamp), T});
      KeyframeState s;
      s.stamp = m.stamp;
      s.set_pose(T);
      if (auto last = ctx_->graph().latest_keyframe()) s.accel_bias = last->accel_bias, s.gyro_bias = last->gyro_bias;
      Transaction tx = ctx_->transaction();
      const KeyframeId id = tx.add_keyframe(s);
      tx.add_factor("pose",
                    std::make_shared<ceres::AutoDiffCostFunction<PosePrior, 6, 4, 3>>(new PosePrior{s.rotation, s.position}),
                    {VariableRef::keyframe(id, StateBlock::Rotation), VariableRef::keyframe(id, StateBlock::Position)});
      ctx_->submit(tx);
      ctx_->report_frame_pose(m.stamp, T);
    });
  }

 private:
  PluginContext* ctx_ = nullptr;
  std::vector<Frame>& frames_;
};

struct Outcome {
  std::map<std::string, std::int64_t> counters;
  std::vector<Frame> frames;
  std::vector<std::string> warnings;
  std::size_t imu_factors = 0;
  std::vector<KeyframeState> keyframes;
};

Outcome run(const SyntheticMotion& m, double duration, double gap_from, double gap_to) {
  Outcome out;
  SolverSettings ss;
  FactorGraph graph(ss);
  SchedulerSettings deterministic;
  deterministic.deterministic = true;
  Scheduler sched(graph, deterministic);
  PluginSpec source_spec;
  source_spec.channels = {{"imu", "imu", ""}, {"pose", "custom", ""}};
  sched.add_source("play", std::make_shared<PlaySource>(m, duration, gap_from, gap_to), source_spec, {});
  sched.add_plugin("keyframer", std::make_shared<Keyframer>(out.frames), PluginSpec{}, {});
  const PluginLoader loader({LVIO_PLUGIN_DIR});
  auto lib = loader.load("imu", PluginKind::Plugin);
  const auto spec = lib->spec();
  const ConfigNode node = parse_config_text("{noise_from: params, acc_n: 0.002, gyr_n: 0.0002}", "test.yaml");
  sched.add_plugin("imu", std::shared_ptr<Plugin>(lib->entry().create_plugin()), spec,
                   resolve_params(&node, spec.params, "plugins.imu"));
  sched.run();
  for (const auto* d : sched.diagnostics())
    if (d->owner() == "imu") out.counters = d->counters();
  for (const auto& [key, e] : sched.warnings().entries()) out.warnings.push_back(e.first_message);
  // Every preintegration factor the plugin added; the graph itself keeps only those the window can still reach.
  out.imu_factors = static_cast<std::size_t>(out.counters.count("factors") ? out.counters.at("factors") : 0);
  out.keyframes = graph.keyframes();
  return out;
}

SyntheticMotion moving() {
  SyntheticMotion m;
  m.g = 9.81007 * Eigen::Vector3d(0.25, -0.3, -1).normalized();
  m.ba = Eigen::Vector3d(0.04, -0.03, 0.05);
  m.bg = Eigen::Vector3d(0.004, -0.006, 0.003);
  m.acc_n = 0.002;
  m.gyr_n = 0.0002;
  m.A = Eigen::Vector3d(0.6, 0.4, 0.2);
  m.w = Eigen::Vector3d(3.1, 2.3, 4.0);
  m.a = Eigen::Vector3d(0.5, 0.4, 0.7);
  m.u = Eigen::Vector3d(2.7, 3.3, 1.9);
  return m;
}

std::int64_t counter(const Outcome& r, const std::string& name) {
  const auto it = r.counters.find(name);
  return it == r.counters.end() ? 0 : it->second;
}

TEST(ImuPlugin, AGapWithdrawsThePredictionAndTriggersReinitialization) {
  const Outcome r = run(moving(), 6.0, 3.0, 3.8);
  EXPECT_EQ(counter(r, "gaps"), 1);
  EXPECT_EQ(counter(r, "initialized"), 2) << "once at the start, once after the gap";
  // 31 keyframes (0.0-3.0 s) give 30 intervals, the 23 after the gap (3.8-6.0 s) 22: none spans the gap.
  EXPECT_EQ(r.imu_factors, 52u);
  double worst = 0;
  int predicted_after_gap_before_reinit = 0, predicted_before = 0;
  for (const auto& f : r.frames) {
    const double t = to_seconds(f.stamp - kOffset);
    if (!f.predicted) continue;
    if (t < 3.0) ++predicted_before;
    if (t > 3.0 + 1e-6 && t < 4.7 - 1e-6) ++predicted_after_gap_before_reinit;
    worst = std::max(worst, (f.predicted->translation() - f.truth.translation()).norm());
  }
  std::printf("[figures] pose prediction over one keyframe interval (0.1 s): worst position error %.2e m\n", worst);
  EXPECT_GT(predicted_before, 15) << "predicting from the first initialization (at 0.9 s) on";
  EXPECT_EQ(predicted_after_gap_before_reinit, 0) << "withdrawn until re-initialized";
  EXPECT_LT(worst, 0.005);
  const KeyframeState last = r.keyframes.back();
  const SyntheticMotion m = moving();
  EXPECT_LT((last.velocity - m.velocity(6.0)).norm(), 0.02) << "velocity from the VIO solve";
  EXPECT_LT((last.gyro_bias - m.bg).norm(), 2e-3);
}

TEST(ImuPlugin, UnexcitingMotionIsRetriedNotCrashed) {
  SyntheticMotion m = moving();
  m.A.setZero();
  m.a.setZero();
  m.v0 = Eigen::Vector3d(1.0, 0.2, 0);
  const Outcome r = run(m, 3.0, 10, 10);
  EXPECT_EQ(counter(r, "initialized"), 0);
  EXPECT_GE(counter(r, "init_attempts"), 5) << "one at 10 keyframes, then every 3 more";
  EXPECT_EQ(counter(r, "init_failures"), counter(r, "init_attempts"));
  EXPECT_EQ(r.imu_factors, 0u);
  bool reported = false;
  for (const auto& w : r.warnings) reported |= w.find("not exciting") != std::string::npos &&
                                               w.find("retrying") != std::string::npos;
  EXPECT_TRUE(reported);
  for (const auto& f : r.frames) EXPECT_FALSE(f.predicted);
}

}  // namespace
