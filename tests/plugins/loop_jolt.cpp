// loop_jolt: a synthetic loop closure, for the tests of global corrections. Once, on the solved keyframe `at`
// seconds into the run, it ties that keyframe to the one `back` seconds before it with their current relative
// pose displaced by `offset` (m, world frame): as if a loop had found the drift. It then asks for a global solve
// that moves the window with the correction (WindowMotion::Follow). A run with it, compared with a run without,
// shows whether the window, its landmarks and the lidar map move with the corrected keyframes, and whether
// tracking goes on from there without a jump.
#include <deque>
#include <optional>

#include "lvio/plugin.hpp"
#include "lvio/relative_pose_factor.hpp"

namespace {
using namespace lvio;

class LoopJolt final : public Plugin {
 public:
  static PluginSpec spec() {
    PluginSpec s;
    s.description = "A synthetic loop constraint that displaces the current keyframe, once (tests only).";
    s.params = {
        ParamSpec::real("at", 10.0, "s", "when, after the first keyframe", 0, 1e6),
        ParamSpec::real("back", 8.0, "s", "how far back the loop's other keyframe is", 0.1, 1e6),
        ParamSpec::reals("offset", "[2.0, 0.0, 0.0]", "m", "the displacement of the current keyframe (world frame)"),
        ParamSpec::real("sigma", 0.01, "m", "standard deviation of the loop's translation (rotation: sigma/10 rad)",
                        1e-6, 10),
    };
    return s;
  }

  void configure(PluginContext& ctx, const Params& params) override {
    ctx_ = &ctx;
    at_ = from_seconds(params.get_double("at"));
    back_ = from_seconds(params.get_double("back"));
    const std::vector<double>& offset = params.get_doubles("offset");
    if (offset.size() != 3) throw std::invalid_argument("offset: expected 3 numbers (m), got " + std::to_string(offset.size()));
    offset_ = Eigen::Vector3d(offset[0], offset[1], offset[2]);
    sigma_ = params.get_double("sigma");
    ctx.register_pose_graph_family("loop", {});
  }

  void on_keyframe(const KeyframeEvent& ev) override {
    if (!first_) first_ = ev.stamp;
    keyframes_.push_back(ev);
    if (!target_ && ev.stamp - *first_ >= at_) target_ = ev;
  }

  void on_optimized(const OptimizationEvent& ev) override {
    if (done_ || !target_ || ev.global || !ev.report.snapshot) return;
    const KeyframeState* now = ev.report.snapshot->keyframe(target_->id);
    if (!now) return;
    const KeyframeEvent* old = nullptr;
    for (const KeyframeEvent& k : keyframes_)
      if (k.stamp <= target_->stamp - back_) old = &k;
    const auto old_state = old ? ctx_->graph().keyframe(old->id) : std::nullopt;
    if (!old_state) return;
    done_ = true;
    Eigen::Isometry3d displaced = now->pose();
    displaced.translation() += offset_;
    const Matrix6d information =
        (RelativePoseFactor::diagonal_sqrt_information(sigma_, sigma_ / 10).transpose() *
         RelativePoseFactor::diagonal_sqrt_information(sigma_, sigma_ / 10));
    Transaction tx = ctx_->pose_graph_transaction();
    add_relative(tx, "loop", old->id, target_->id, old_state->pose().inverse() * displaced, information);
    ctx_->submit_to_pose_graph(tx);
    ctx_->diagnostics().count("loops");
    ctx_->request_global_optimization(WindowMotion::Follow);
  }

 private:
  PluginContext* ctx_ = nullptr;
  Timestamp at_ = 0, back_ = 0;
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();
  double sigma_ = 0.01;
  std::optional<Timestamp> first_;
  std::deque<KeyframeEvent> keyframes_;
  std::optional<KeyframeEvent> target_;
  bool done_ = false;
};

}  // namespace

LVIO_EXPORT_PLUGIN(LoopJolt, "loop_jolt")
