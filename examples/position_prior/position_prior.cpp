// position_prior: ties keyframes to absolute position fixes. This is the plugin docs/writing-a-plugin.md walks
// through, and the one the out-of-tree test builds against an installed core.
#include <ceres/autodiff_cost_function.h>

#include <cmath>
#include <deque>

#include "lvio/plugin.hpp"
#include "lvio/synthetic/messages.hpp"

namespace {

// The factor: how far a keyframe's position is from the fix, in standard deviations.
struct PositionFactor {
  Eigen::Vector3d fix;
  double inv_sigma;

  template <class T>
  bool operator()(const T* p, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (p[k] - T(fix[k])) * T(inv_sigma);
    return true;
  }
};

class PositionPrior final : public lvio::Plugin {
 public:
  // What --describe prints, and what the config is validated against.
  static lvio::PluginSpec spec() {
    lvio::PluginSpec s;
    s.description = "Absolute position factors from position fixes, matched to keyframes by time.";
    s.channels = {{"fix", "custom:synthetic.position_fix", "absolute positions in the world frame"}};
    s.params = {
        lvio::ParamSpec::real("max_time_offset", 0.02, "s", "largest fix-to-keyframe time difference", 0, 10),
        lvio::ParamSpec::integer("global_every", 10, "fixes", "request a global optimization this often", 1, 1000000),
    };
    return s;
  }

  void configure(lvio::PluginContext& ctx, const lvio::Params& params) override {
    ctx_ = &ctx;
    max_offset_ = lvio::from_seconds(params.get_double("max_time_offset"));
    global_every_ = params.get_int("global_every");
    lvio::FamilyOptions family;
    family.loss = lvio::RobustLoss::Huber;
    family.loss_scale = 3.0;  // a fix more than 3 sigma off is down-weighted
    ctx.register_family("position", family);             // the sliding window
    ctx.register_pose_graph_family("position", family);  // every keyframe, in global optimizations
    ctx.subscribe(ctx.channel("fix"), [this](const lvio::Measurement& m) { on_fix(m); });
  }

  void on_keyframe(const lvio::KeyframeEvent& ev) override {
    keyframes_.push_back(ev);
    if (keyframes_.size() > 100) keyframes_.pop_front();
    match();
  }

  void on_finish() override { ctx_->request_global_optimization(); }

 private:
  void on_fix(const lvio::Measurement& m) {
    const auto& data = std::get<lvio::CustomData>(m.payload);
    const auto* fix = std::any_cast<lvio::synthetic::PositionFix>(&data.value);
    if (!fix) return ctx_->diagnostics().warn("payload", "ignoring '" + data.type + "' on the fix channel");
    fixes_.push_back({m.stamp, *fix});
    if (fixes_.size() > 100) fixes_.pop_front();
    match();
  }

  // Each fix is used once, on the keyframe closest in time within max_time_offset.
  void match() {
    for (auto f = fixes_.begin(); f != fixes_.end();) {
      const lvio::KeyframeEvent* best = nullptr;
      for (const auto& kf : keyframes_)
        if (std::llabs(kf.stamp - f->first) <= max_offset_ &&
            (!best || std::llabs(kf.stamp - f->first) < std::llabs(best->stamp - f->first)))
          best = &kf;
      if (!best) {
        ++f;
        continue;
      }
      auto cost = std::make_shared<ceres::AutoDiffCostFunction<PositionFactor, 3, 3>>(
          new PositionFactor{f->second.position, 1.0 / f->second.sigma});
      const auto block = lvio::VariableRef::keyframe(best->id, lvio::StateBlock::Position);
      lvio::Transaction tx = ctx_->transaction();
      tx.add_factor("position", cost, {block});
      ctx_->submit(tx);
      lvio::Transaction global = ctx_->pose_graph_transaction();
      global.add_factor("position", cost, {block});
      ctx_->submit_to_pose_graph(global);
      ctx_->diagnostics().count("fixes_used");
      if (++used_ % global_every_ == 0) ctx_->request_global_optimization();
      f = fixes_.erase(f);
    }
  }

  lvio::PluginContext* ctx_ = nullptr;
  lvio::Timestamp max_offset_ = 0;
  std::int64_t global_every_ = 10, used_ = 0;
  std::deque<lvio::KeyframeEvent> keyframes_;
  std::deque<std::pair<lvio::Timestamp, lvio::synthetic::PositionFix>> fixes_;
};

}  // namespace

LVIO_EXPORT_PLUGIN(PositionPrior, "position_prior")
