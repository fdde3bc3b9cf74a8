// Dead-reckons from odometry increments, makes a keyframe every few metres or seconds, and ties consecutive
// keyframes with a relative pose factor (family "odometry").
#include <cmath>

#include "lvio/param_table.hpp"
#include "lvio/plugin.hpp"
#include "lvio/relative_pose_factor.hpp"
#include "lvio/observations.hpp"

namespace lvio::odometry {
namespace {

struct OdometryOptions {
  double keyframe_distance = 2.0;  // m
  double keyframe_interval = 1.0;  // s
};

const ParamTable<OdometryOptions>& table() {
  using O = OdometryOptions;
  static const ParamTable<O> t =
      ParamTable<O>()
          .real("keyframe_distance", &O::keyframe_distance, "m", "distance travelled that triggers a keyframe", 0.01, 1000)
          .real("keyframe_interval", &O::keyframe_interval, "s", "time that triggers a keyframe when moving slowly", 0.01,
                3600);
  return t;
}

class OdometryPlugin final : public Plugin {
 public:
  static PluginSpec spec() {
    PluginSpec s;
    s.description = "Keyframes and relative pose factors from odometry increments.";
    s.channels = {{"odom", "custom:" + std::string(kOdometryIncrementType), "body-frame motion increments"}};
    s.params = table().specs();
    return s;
  }

  void configure(PluginContext& ctx, const Params& p) override {
    ctx_ = &ctx;
    const OdometryOptions o = table().fill(p);
    keyframe_distance_ = o.keyframe_distance;
    keyframe_interval_ = from_seconds(o.keyframe_interval);
    FamilyOptions family;
    ctx.register_family("odometry", family);
    ctx.subscribe(ctx.channel("odom"), [this](const Measurement& m) { on_odometry(m); });
  }

 private:
  void on_odometry(const Measurement& m) {
    const auto& data = std::get<CustomData>(m.payload);
    const auto* delta = std::any_cast<OdometryIncrement>(&data.value);
    if (!delta) {
      ctx_->diagnostics().warn("payload", "ignoring a message of type '" + data.type + "' on the odometry channel");
      return;
    }
    if (last_keyframe_ == 0) {
      KeyframeState first;
      first.stamp = m.stamp;
      Transaction tx = ctx_->transaction();
      last_keyframe_ = tx.add_keyframe(first);
      ctx_->submit(tx);
      keyframe_stamp_ = m.stamp;
      ctx_->report_frame_pose(m.stamp, first.pose());
      return;
    }
    since_keyframe_ = since_keyframe_ * delta->delta;
    distance_ += delta->delta.translation().norm();
    var_t_ += delta->sigma_translation * delta->sigma_translation;
    var_r_ += delta->sigma_rotation * delta->sigma_rotation;
    const auto kf = ctx_->graph().keyframe(last_keyframe_);
    const Eigen::Isometry3d T_world = (kf ? kf->pose() : Eigen::Isometry3d::Identity()) * since_keyframe_;

    if (distance_ >= keyframe_distance_ || m.stamp - keyframe_stamp_ >= keyframe_interval_) {
      KeyframeState s;
      s.stamp = m.stamp;
      s.set_pose(T_world);
      Transaction tx = ctx_->transaction();
      const KeyframeId id = tx.add_keyframe(s);
      auto cost = std::make_shared<RelativePoseFactor>(since_keyframe_, std::sqrt(var_t_), std::sqrt(var_r_));
      tx.add_factor(
          "odometry", cost,
          {VariableRef::keyframe(last_keyframe_, StateBlock::Rotation),
           VariableRef::keyframe(last_keyframe_, StateBlock::Position), VariableRef::keyframe(id, StateBlock::Rotation),
           VariableRef::keyframe(id, StateBlock::Position)});
      ctx_->submit(tx);
      ctx_->diagnostics().count("keyframes");
      last_keyframe_ = id;
      keyframe_stamp_ = m.stamp;
      since_keyframe_ = Eigen::Isometry3d::Identity();
      distance_ = var_t_ = var_r_ = 0;
    }
    ctx_->report_frame_pose(m.stamp, T_world);
  }

  PluginContext* ctx_ = nullptr;
  double keyframe_distance_ = 0;
  Timestamp keyframe_interval_ = 0;
  KeyframeId last_keyframe_ = 0;
  Timestamp keyframe_stamp_ = 0;
  Eigen::Isometry3d since_keyframe_ = Eigen::Isometry3d::Identity();
  double distance_ = 0, var_t_ = 0, var_r_ = 0;
};

}  // namespace
}  // namespace lvio::odometry

LVIO_EXPORT_PLUGIN(lvio::odometry::OdometryPlugin, "odometry")
