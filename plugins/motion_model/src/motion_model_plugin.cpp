// A ground vehicle's motion model: keyframes on a clock channel when no other plugin makes them, and
// constant-velocity, attitude random-walk and non-holonomic factors between consecutive keyframes.
#include <cmath>

#include "lvio/param_table.hpp"
#include "lvio/plugin.hpp"
#include "motion_factors.hpp"

namespace lvio::motion_model {
namespace {

struct MotionOptions {
  bool create_keyframes = true;
  double keyframe_interval = 0.1;  // s
  double accel_noise = 1.0;        // m/s²/√Hz
  double gyro_noise = 0.5;         // rad/s/√Hz
  bool nonholonomic = true;
  double lateral_sigma = 0.1;   // m/s
  double vertical_sigma = 0.1;  // m/s
  double backward_sigma = 0.5;  // m/s
  bool report_frames = true;
};

const ParamTable<MotionOptions>& table() {
  using O = MotionOptions;
  static const ParamTable<O> t =
      ParamTable<O>()
          .boolean("create_keyframes", &O::create_keyframes, "make a keyframe per keyframe_interval on the clock channel")
          .real("keyframe_interval", &O::keyframe_interval, "s", "time between keyframes this plugin makes", 0.001, 60)
          .real("accel_noise", &O::accel_noise, "m/s²/√Hz", "white-noise acceleration density", 1e-4, 100)
          .real("gyro_noise", &O::gyro_noise, "rad/s/√Hz", "attitude random-walk density", 1e-5, 10)
          .boolean("nonholonomic", &O::nonholonomic, "no side slip and no vertical velocity in the body frame")
          .real("lateral_sigma", &O::lateral_sigma, "m/s", "side-slip velocity allowed", 1e-4, 100)
          .real("vertical_sigma", &O::vertical_sigma, "m/s", "vertical body velocity allowed", 1e-4, 100)
          .real("backward_sigma", &O::backward_sigma, "m/s", "reversing speed allowed (large: a vehicle that reverses)",
                1e-4, 1e6)
          .boolean("report_frames", &O::report_frames, "report one pose per clock message (the output trajectory)");
  return t;
}

class MotionModelPlugin final : public Plugin {
 public:
  static PluginSpec spec() {
    PluginSpec s;
    s.description = "Vehicle motion prior between keyframes; makes keyframes on a clock channel if asked.";
    s.channels = {{"clock", "any", "messages that set frame times (e.g. the camera); payload is not read"}};
    s.params = table().specs();
    return s;
  }

  void configure(PluginContext& ctx, const Params& p) override {
    ctx_ = &ctx;
    o_ = table().fill(p);
    interval_ = from_seconds(o_.keyframe_interval);
    FamilyOptions family;
    ctx.register_family("motion", family);
    ctx.register_family("nonholonomic", family);
    ctx.subscribe(ctx.channel("clock"), [this](const Measurement& m) { on_clock(m.stamp); });
  }

  void on_keyframe(const KeyframeEvent& ev) override {
    if (ev.created_by == ctx_->instance_name()) return;  // its factors came with it
    Transaction tx = ctx_->transaction();
    link(ev.id, ev.stamp, tx);
    ctx_->submit(tx);
  }

 private:
  // The motion factors from the previous keyframe to keyframe `id`, and its non-holonomic one.
  void link(KeyframeId id, Timestamp stamp, Transaction& tx) {
    if (previous_ != 0 && stamp > previous_stamp_) {
      const double dt = to_seconds(stamp - previous_stamp_);
      tx.add_factor("motion", std::shared_ptr<ceres::CostFunction>(ConstantVelocityFactor::create(dt, o_.accel_noise)),
                    {VariableRef::keyframe(previous_, StateBlock::Position),
                     VariableRef::keyframe(previous_, StateBlock::Velocity),
                    VariableRef::keyframe(id, StateBlock::Position), VariableRef::keyframe(id, StateBlock::Velocity)});
      tx.add_factor("motion", std::shared_ptr<ceres::CostFunction>(AttitudeRandomWalkFactor::create(dt, o_.gyro_noise)),
                    {VariableRef::keyframe(previous_, StateBlock::Rotation),
                    VariableRef::keyframe(id, StateBlock::Rotation)});
      ctx_->diagnostics().count("motion_factors");
    }
    if (o_.nonholonomic)
      tx.add_factor("nonholonomic",
                   std::shared_ptr<ceres::CostFunction>(NonHolonomicFactor::create(o_.lateral_sigma, o_.vertical_sigma, o_.backward_sigma)),
                    {VariableRef::keyframe(id, StateBlock::Rotation), VariableRef::keyframe(id, StateBlock::Velocity)});
    previous_ = id;
    previous_stamp_ = stamp;
  }

  // Constant velocity from the newest keyframe; the heading follows the velocity once the vehicle moves.
  KeyframeState predict(const std::optional<KeyframeState>& from, Timestamp t) const {
    KeyframeState s;
    s.stamp = t;
    if (!from) return s;
    s = *from;
    s.stamp = t;
    s.position += from->velocity * to_seconds(t - from->stamp);
    const Eigen::Vector2d horizontal = from->velocity.head<2>();
    const Eigen::Vector3d forward = from->rotation * Eigen::Vector3d::UnitX();
    // Only a velocity ahead of the vehicle turns it: early velocity estimates are noisy, and turning to one that
    // points backwards would start the vehicle reversing, a minimum the solver does not leave.
    if (horizontal.norm() > 1.0 && horizontal.dot(forward.head<2>()) > 0) {
      const double turn = std::atan2(horizontal.y(), horizontal.x()) - std::atan2(forward.y(), forward.x());
      s.rotation = (Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * from->rotation).normalized();
    }
    return s;
  }

  void on_clock(Timestamp stamp) {
    auto latest = ctx_->graph().latest_keyframe();
    if (o_.create_keyframes && (!latest || stamp - latest->stamp >= interval_ - interval_ / 100)) {
      Transaction tx = ctx_->transaction();
      const KeyframeId id = tx.add_keyframe(predict(latest, stamp));
      link(id, stamp, tx);
      ctx_->submit(tx);
      latest = ctx_->graph().latest_keyframe();
    }
    if (o_.report_frames) ctx_->report_frame_pose(stamp, predict(latest, stamp).pose());
  }

  PluginContext* ctx_ = nullptr;
  MotionOptions o_;
  Timestamp interval_ = 0;
  KeyframeId previous_ = 0;
  Timestamp previous_stamp_ = 0;
};

}  // namespace
}  // namespace lvio::motion_model

LVIO_EXPORT_PLUGIN(lvio::motion_model::MotionModelPlugin, "motion_model")
