// A built-in source that needs no data files: a vehicle driving a smooth loop, seen through noisy odometry
// increments and noisy absolute position fixes. It carries the demo until the simulator replaces it.
#include <cmath>
#include <deque>
#include <random>

#include "lvio/source.hpp"
#include "lvio/observations.hpp"
#include "lvio/synthetic/messages.hpp"

namespace lvio::synthetic {
namespace {

Eigen::Isometry3d pose_at(double t, double speed, double turn_rate) {
  // Heading of a loop with varying curvature; position integrated in small steps from t = 0.
  auto heading = [&](double s) { return turn_rate * s + 0.6 * std::sin(0.2 * s); };
  const int steps = std::max(1, static_cast<int>(t * 200));
  const double h = t / steps;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < steps; ++i) {
    const double mid = (i + 0.5) * h;
    p += speed * h * Eigen::Vector3d(std::cos(heading(mid)), std::sin(heading(mid)), 0.0);
  }
  p.z() = 0.5 * std::sin(0.05 * t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(heading(t), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

Eigen::Isometry3d perturb(const Eigen::Isometry3d& T, const Eigen::Vector3d& dt, const Eigen::Vector3d& dr) {
  Eigen::Isometry3d N = Eigen::Isometry3d::Identity();
  if (dr.norm() > 0) N.linear() = Eigen::AngleAxisd(dr.norm(), dr.normalized()).toRotationMatrix();
  N.translation() = dt;
  return T * N;
}

bool in_span(const std::vector<double>& span, double t) { return span.size() == 2 && t >= span[0] && t < span[1]; }

class SyntheticSource final : public Source {
 public:
  static PluginSpec spec() {
    PluginSpec s;
    s.description = "Seeded synthetic drive: odometry increments and position fixes with exact ground truth.";
    s.channels = {{"odom", "custom:" + std::string(kOdometryIncrementType), "body-frame motion since the last message"},
                  {"fix", "custom:" + std::string(PositionFix::kType), "absolute position in the world frame"}};
    s.params = {
        ParamSpec::real("duration", 60, "s", "length of the drive", 0.1, 36000),
        ParamSpec::real("start_time", 1600000000.0, "s", "stamp of the first message", 0),
        ParamSpec::real("odom_rate", 10, "Hz", "odometry message rate", 0.1, 1000),
        ParamSpec::integer("fix_every", 10, "odometry messages", "one fix per this many odometry messages", 1, 100000),
        ParamSpec::real("speed", 5, "m/s", "vehicle speed", 0, 100),
        ParamSpec::real("turn_rate", 0.12, "rad/s", "mean yaw rate of the loop", -3, 3),
        ParamSpec::real("sigma_translation", 0.03, "m", "odometry translation noise per increment", 0, 10),
        ParamSpec::real("sigma_rotation", 0.003, "rad", "odometry rotation noise per increment", 0, 1),
        ParamSpec::real("fix_sigma", 1.0, "m", "position fix noise per axis", 1e-6, 100),
        ParamSpec::reals("odom_blackout", "[]", "s", "[start, end] after the first stamp with no odometry"),
        ParamSpec::reals("fix_blackout", "[]", "s", "[start, end] after the first stamp with no fixes"),
        ParamSpec::integer("seed", 1, "", "random seed of the noise", 0),
    };
    return s;
  }

  void configure(SourceContext& ctx, const Params& p) override {
    for (const char* key : {"odom_blackout", "fix_blackout"}) {
      const auto& span = p.get_doubles(key);
      if (!span.empty() && (span.size() != 2 || span[1] <= span[0]))
        throw ConfigError(p.where(key) + ": expected [start, end] with end > start");
    }
    const std::string odom = ctx.channel("odom"), fix = ctx.channel("fix");
    std::mt19937_64 rng(static_cast<std::uint64_t>(p.get_int("seed")));
    std::normal_distribution<double> normal(0.0, 1.0);
    // One draw per statement: argument evaluation order is unspecified, and the stream must not depend on it.
    auto noise3 = [&](double sigma) {
      Eigen::Vector3d v;
      for (int k = 0; k < 3; ++k) v[k] = normal(rng) * sigma;
      return v;
    };

    const double rate = p.get_double("odom_rate"), speed = p.get_double("speed"), turn = p.get_double("turn_rate");
    const double st = p.get_double("sigma_translation"), sr = p.get_double("sigma_rotation");
    const double fs = p.get_double("fix_sigma");
    const auto fix_every = p.get_int("fix_every");
    const Timestamp t0 = from_seconds(p.get_double("start_time"));
    const auto n = static_cast<std::int64_t>(std::floor(p.get_double("duration") * rate)) + 1;

    Eigen::Isometry3d last_emitted = pose_at(0, speed, turn);
    for (std::int64_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / rate;
      const Timestamp stamp = t0 + from_seconds(t);
      const Eigen::Isometry3d T = pose_at(t, speed, turn);
      truth_.push_back({stamp, T});
      if (!in_span(p.get_doubles("odom_blackout"), t)) {
        OdometryIncrement d;
        d.delta = perturb(last_emitted.inverse() * T, noise3(st), noise3(sr));
        d.sigma_translation = std::max(st, 1e-4);
        d.sigma_rotation = std::max(sr, 1e-5);
        queue_.push_back(std::make_shared<Measurement>(Measurement{stamp, odom, CustomData{kOdometryIncrementType, d}}));
        last_emitted = T;
      }
      if (i % fix_every == 0 && !in_span(p.get_doubles("fix_blackout"), t)) {
        PositionFix f;
        f.position = T.translation() + noise3(fs);
        f.sigma = fs;
        queue_.push_back(std::make_shared<Measurement>(Measurement{stamp, fix, CustomData{PositionFix::kType, f}}));
      }
    }
    frames_ = static_cast<std::size_t>(n);
  }

  MeasurementPtr next() override {
    if (queue_.empty()) return nullptr;
    MeasurementPtr m = queue_.front();
    queue_.pop_front();
    return m;
  }
  std::optional<std::size_t> frame_count() const override { return frames_; }
  std::vector<StampedPose> ground_truth() const override { return truth_; }

 private:
  std::deque<MeasurementPtr> queue_;
  std::vector<StampedPose> truth_;
  std::size_t frames_ = 0;
};

}  // namespace
}  // namespace lvio::synthetic

LVIO_EXPORT_SOURCE(lvio::synthetic::SyntheticSource, "synthetic")
