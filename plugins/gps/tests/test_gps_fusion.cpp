// GPS + motion model end to end: noisy 1 Hz fixes with multipath outliers on a 60 s circular drive.
#include <gtest/gtest.h>

#include <GeographicLib/LocalCartesian.hpp>
#include <random>

#include "lvio/host/config.hpp"
#include "lvio/host/plugin_loader.hpp"
#include "lvio/host/scheduler.hpp"

namespace {
using namespace lvio;

constexpr double kRadius = 50, kSpeed = 10, kDuration = 60;
constexpr double kLat = 49.011, kLon = 8.4165, kAlt = 115;  // Karlsruhe

Eigen::Vector3d truth(double t) {
  const double a = kSpeed / kRadius * t;
  return {kRadius * std::sin(a), kRadius * (1 - std::cos(a)), 0.0};
}

class DriveSource final : public Source {
 public:
  explicit DriveSource(int outlier_every) {
    GeographicLib::LocalCartesian enu(kLat, kLon, kAlt);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0, 1.0);
    for (int i = 0; i <= kDuration * 10; ++i) {
      const double t = i / 10.0;
      const Timestamp stamp = from_seconds(1000 + t);
      items_.push_back(std::make_shared<Measurement>(Measurement{stamp, "clock", CustomData{"tick", i}}));
      if (i % 10 != 0) continue;
      Eigen::Vector3d p = truth(t);
      if (i > 0) {
        for (int k = 0; k < 3; ++k) p[k] += noise(rng);
        if (outlier_every && (i / 10) % outlier_every == 0) p += Eigen::Vector3d(30, -25, 0);  // multipath
      }
      GnssFix fix;
      enu.Reverse(p.x(), p.y(), p.z(), fix.latitude_deg, fix.longitude_deg, fix.altitude_m);
      fix.status = GnssStatus::Single;
      fix.covariance_enu = Eigen::Matrix3d::Identity();
      items_.push_back(std::make_shared<Measurement>(Measurement{stamp, "gnss", fix}));
    }
  }
  void configure(SourceContext&, const Params&) override {}
  MeasurementPtr next() override {
    if (next_ >= items_.size()) return nullptr;
    return items_[next_++];
  }

 private:
  std::vector<MeasurementPtr> items_;
  std::size_t next_ = 0;
};

struct Outcome {
  double rmse = 0, max = 0, heading_error_deg = 0;
  std::int64_t rejected = 0, rejected_consensus = 0;
};

Outcome run(int outlier_every, const std::string& gps_yaml) {
  SolverSettings ss;
  ss.anchor_first_keyframe = false;  // the world frame is ENU
  ss.window_size = 30;
  FactorGraph graph(ss);
  SchedulerSettings deterministic;
  deterministic.deterministic = true;
  Scheduler sched(graph, deterministic);
  PluginSpec source_spec;
  source_spec.channels = {{"clock", "custom", ""}, {"gnss", "gnss_fix", ""}};
  sched.add_source("drive", std::make_shared<DriveSource>(outlier_every), source_spec, {});
  const PluginLoader loader({LVIO_PLUGIN_DIR});
  std::vector<std::shared_ptr<PluginLibrary>> libs;
  for (const auto& [name, yaml] : {std::pair<std::string, std::string>{"motion_model", "{}"}, {"gps", gps_yaml}}) {
    auto lib = loader.load(name, PluginKind::Plugin);
    const auto spec = lib->spec();
    const ConfigNode node = parse_config_text(yaml, "test.yaml");
    sched.add_plugin(name, std::shared_ptr<Plugin>(lib->entry().create_plugin()), spec,
                     resolve_params(&node, spec.params, "plugins." + name));
    libs.push_back(lib);
  }
  const RunStats stats = sched.run();
  Outcome o;
  double sum = 0, heading = 0;
  int moving = 0;
  for (const auto& f : stats.trajectory) {
    const double t = to_seconds(f.stamp) - 1000;
    const double e = (f.pose.translation() - truth(t)).norm();
    sum += e * e;
    o.max = std::max(o.max, e);
    if (t > 5) {
      const Eigen::Vector3d fwd = f.pose.rotation() * Eigen::Vector3d::UnitX();
      const double true_heading = kSpeed / kRadius * t;
      heading += std::abs(std::remainder(std::atan2(fwd.y(), fwd.x()) - true_heading, 2 * M_PI));
      ++moving;
    }
  }
  o.rmse = std::sqrt(sum / static_cast<double>(stats.trajectory.size()));
  o.heading_error_deg = heading / moving * 180 / M_PI;
  for (const auto* d : sched.diagnostics()) {
    if (d->owner() != "gps") continue;
    const auto c = d->counters();
    if (c.count("rejected_gate")) o.rejected = c.at("rejected_gate");
    if (c.count("rejected_consensus")) o.rejected_consensus = c.at("rejected_consensus");
  }
  return o;
}

TEST(GpsFusion, SmoothsNoisyFixesAndRecoversTheHeading) {
  const Outcome o = run(0, "{}");
  std::printf("[figures] clean: rmse %.3f m, max %.3f m, heading error %.2f deg\n", o.rmse, o.max, o.heading_error_deg);
  // Under 0.9 m while the global solve was a batch over every GPS and motion factor; the keyframe pose graph
  // (relative window constraints without velocities, plus the fixes) smooths less: 1.20 m (docs/benchmarks.md).
  EXPECT_LT(o.rmse, 1.4) << "1 m fix noise, smoothed by the motion model";
  EXPECT_LT(o.heading_error_deg, 5.0) << "heading is observable through the non-holonomic factor";
  EXPECT_EQ(o.rejected, 0);
}

TEST(GpsFusion, TheGateRejectsMultipathOutliers) {
  // 1 Hz fixes: the spike filter's reach (40 m/s for 1 s) cannot tell a 39 m jump, so this is the gate's job.
  const Outcome gated = run(12, "{gate_after: 5}");
  const Outcome open = run(12, "{gate_after: 5, gate_chi2: 1e9}");
  std::printf("[figures] outliers, gated: rmse %.3f m, max %.3f m, %lld rejected; ungated: rmse %.3f m, max %.3f m\n",
              gated.rmse, gated.max, static_cast<long long>(gated.rejected), open.rmse, open.max);
  EXPECT_GE(gated.rejected, 4) << "5 outliers of ~39 m in 60 s";
  EXPECT_LE(gated.rejected, 7) << "good fixes are not rejected en masse";
  EXPECT_LT(gated.rmse, 1.6);  // 1.0 with the batch global solve, see SmoothsNoisyFixesAndRecoversTheHeading
  EXPECT_GT(open.max, 1.5 * gated.max) << "without the gate the outliers pull the trajectory";
}

TEST(GpsFusion, UngatedFixesMustAgreeWithTheRecentOnes) {
  // The first 20 fixes are taken without the gate while the estimate settles; the outliers among them (at 7 and
  // 14 s, 39 m jumps the spike filter cannot tell at 1 Hz) disagree with the fix before them and stay out.
  const Outcome o = run(7, "{}");
  std::printf("[figures] outliers at the start: rmse %.3f m, max %.3f m, %lld rejected by consensus\n", o.rmse, o.max,
              static_cast<long long>(o.rejected_consensus));
  EXPECT_EQ(o.rejected_consensus, 2);
  EXPECT_LT(o.rmse, 2.2);  // 3.0 m (max 11.1 m) when the ungated fixes were all taken
  EXPECT_LT(o.max, 5.0);
}

}  // namespace
