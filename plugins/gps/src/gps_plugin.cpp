// GNSS fixes as position factors: local ENU through GeographicLib, a covariance floor, a status filter, a chi²
// innovation gate against the current estimate, and a world-to-ENU alignment estimated in the graph.
#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>
#include <deque>
#include <optional>

#include "gps_position_factor.hpp"
#include "fix_screening.hpp"
#include "spike_filter.hpp"
#include "lvio/param_table.hpp"
#include "lvio/plugin.hpp"

namespace lvio::gps {
namespace {

struct GpsOptions {
  GnssStatus min_status = GnssStatus::Single;
  double covariance_floor = 1.0;    // m²
  double max_time_offset = 0.1;     // s
  double gate_chi2 = 16.27;         // chi² with 3 dof, p = 0.001
  double prediction_sigma = 2.0;    // m
  double prediction_growth = 3.0;   // m/s
  std::int64_t gate_after = 20;     // fixes
  std::int64_t max_rejections = 10; // fixes
  double align_distance = 10.0;     // m
  std::int64_t global_every = 50;   // fixes
  double max_speed = 40.0;          // m/s
};

const ParamTable<GpsOptions>& table() {
  using O = GpsOptions;
  static const ParamTable<O> t =
      ParamTable<O>()
          .choice("min_status", &O::min_status, "weakest fix status used",
                  std::vector<std::pair<std::string, GnssStatus>>{{"single", GnssStatus::Single},
                                                                  {"sbas", GnssStatus::Sbas},
                                                                  {"dgps", GnssStatus::Dgps},
                                                                  {"rtk_float", GnssStatus::RtkFloat},
                                                                  {"rtk_fixed", GnssStatus::RtkFixed}})
          .real("covariance_floor", &O::covariance_floor, "m²", "smallest variance per axis trusted", 0, 1e6)
          .real("max_time_offset", &O::max_time_offset, "s", "largest fix-to-keyframe time difference", 0, 10)
          .real("gate_chi2", &O::gate_chi2, "", "innovation gate, chi² with 3 dof (16.27: p = 0.001)", 0.1, 1e9)
          .real("prediction_sigma", &O::prediction_sigma, "m", "uncertainty of the predicted position in the gate", 0.01, 1e4)
          .real("prediction_growth", &O::prediction_growth, "m/s", "growth of that uncertainty since the last accepted fix",
                0, 1e4)
          .integer("gate_after", &O::gate_after, "fixes",
                   "fixes accepted without the gate at the start and after a reset; the gate resumes with the first "
                   "fix after them that it would pass", 0, 1000000)
          .integer("max_rejections", &O::max_rejections, "fixes", "consecutive rejections before the gate resets", 1, 1000000)
          .real("align_distance", &O::align_distance, "m", "travel before the world-to-ENU yaw is estimated", 0, 1e5)
          .integer("global_every", &O::global_every, "fixes", "request a global optimization this often", 1, 1000000)
          .real("max_speed", &O::max_speed, "m/s", "fastest the vehicle moves; a fix beyond reach of both neighbours is a spike",
                0.1, 1000);
  return t;
}

class GpsPlugin final : public Plugin {
 public:
  static PluginSpec spec() {
    PluginSpec s;
    s.description = "GNSS position factors in local ENU with an outlier gate and world-to-ENU alignment.";
    s.channels = {{"gnss", "gnss_fix", "GNSS fixes with covariance and status"}};
    s.params = table().specs();
    return s;
  }

  void configure(PluginContext& ctx, const Params& p) override {
    ctx_ = &ctx;
    o_ = table().fill(p);
    ungated_left_ = o_.gate_after;
    spikes_.emplace(o_.max_speed);
    // Squared, not robust: the spike filter, the gate and the consensus test decide which fixes are outliers, and
    // a robust kernel on the fixes they let in caps the pull of good fixes exactly when the estimate is far from
    // them, so that a prior or fixed keyframes holding it there win (docs/benchmarks.md, ninth session).
    FamilyOptions family;
    family.loss = RobustLoss::None;
    ctx.register_family("gps", family);               // the sliding window
    ctx.register_pose_graph_family("gps", family);  // every keyframe, in global optimizations
    // Without an anchored first keyframe nothing else fixes the world frame, so it is ENU itself.
    world_is_enu_ = !ctx.graph().settings().anchor_first_keyframe;
    ctx.subscribe(ctx.channel("gnss"), [this](const Measurement& m) { on_fix(m); });
  }

  void on_keyframe(const KeyframeEvent& ev) override {
    keyframes_.push_back(ev);
    if (keyframes_.size() > 400) keyframes_.pop_front();
    match();
  }

  void on_finish() override {
    for (const auto& f : spikes_->flush()) pending_.push_back(f);
    match();
    ctx_->request_global_optimization();
  }

 private:
  using Fix = EnuFix;
  struct Match {
    Fix fix;
    KeyframeId keyframe;
    double dt;
  };

  void on_fix(const Measurement& m) {
    const auto& f = std::get<GnssFix>(m.payload);
    if (f.status < o_.min_status) return ctx_->diagnostics().count("rejected_status");
    if (!origin_) {
      origin_.emplace(f.latitude_deg, f.longitude_deg, f.altitude_m);
      ctx_->diagnostics().count("origin_set");
    }
    Fix fix{m.stamp, Eigen::Vector3d::Zero(), f.covariance_enu};
    origin_->Forward(f.latitude_deg, f.longitude_deg, f.altitude_m, fix.enu.x(), fix.enu.y(), fix.enu.z());
    for (int k = 0; k < 3; ++k) fix.cov(k, k) = std::max(fix.cov(k, k), o_.covariance_floor);
    const std::size_t spikes_before = spikes_->spikes();
    for (const auto& good : spikes_->push(fix)) pending_.push_back(good);
    const std::size_t spikes = spikes_->spikes() - spikes_before;
    ctx_->diagnostics().count("rejected_spike", static_cast<std::int64_t>(spikes));
    for (std::size_t i = 0; i < spikes; ++i) outcome(m.stamp, true);
    match();
  }

  // Pairs each fix with the keyframe nearest in time, once a keyframe at or after the fix exists (later
  // keyframes can only be farther). Fixes with no keyframe within max_time_offset are counted and dropped.
  void match() {
    while (!pending_.empty() && !keyframes_.empty() && keyframes_.back().stamp >= pending_.front().stamp) {
      const Fix& f = pending_.front();
      const KeyframeEvent* best = nullptr;
      for (const auto& kf : keyframes_)
        if (!best || std::llabs(kf.stamp - f.stamp) < std::llabs(best->stamp - f.stamp)) best = &kf;
      if (std::llabs(best->stamp - f.stamp) <= from_seconds(o_.max_time_offset)) {
        use({f, best->id, to_seconds(f.stamp - best->stamp)});
      } else {
        ctx_->diagnostics().count("unmatched");
      }
      pending_.pop_front();
    }
  }

  void use(const Match& m) {
    if (!alignment_) {
      Transaction tx = ctx_->transaction();
      alignment_ = tx.add_variable("gps.T_enu_world", {0, 0, 0, 0});
      if (world_is_enu_) tx.set_constant(VariableRef::variable(*alignment_), true);
      ctx_->submit(tx);
      Transaction global = ctx_->pose_graph_transaction();
      global_alignment_ = global.add_variable("gps.T_enu_world", {0, 0, 0, 0});
      if (world_is_enu_) {
        global.set_constant(VariableRef::variable(*global_alignment_), true);
        aligned_ = true;
      }
      ctx_->submit_to_pose_graph(global);
    }
    if (!aligned_) {
      waiting_.push_back(m);
      recent_.remember(m.fix);
      if ((m.fix.enu - waiting_.front().fix.enu).norm() < o_.align_distance) return;
      initialise_alignment();
      for (const auto& w : waiting_) add(w);
      waiting_.clear();
      return;
    }
    const bool agrees = agrees_with_recent(m);
    recent_.remember(m.fix);
    if (ungated_left_ > 0 || unsettled_) {
      if (ungated_left_ > 0) --ungated_left_;
      if (!agrees) {
        ctx_->diagnostics().count("rejected_consensus");
        outcome(m.fix.stamp, true);
        return;
      }
      // The gate resumes with the first fix it would pass once the ungated count is spent: before that the
      // estimate has not settled on the fixes, and the gate would turn the good ones away until it reset again.
      unsettled_ = ungated_left_ > 0 || innovation(m).value_or(0.0) > o_.gate_chi2;
    } else if (!passes_gate(m)) {
      return;
    }
    add(m);
  }

  // With the fixes' own velocity when they give one, else the estimate's.
  bool agrees_with_recent(const Match& m) const {
    if (const auto v = recent_.velocity()) return recent_.agrees(m.fix, *v, o_.prediction_growth, o_.gate_chi2);
    const auto kf = ctx_->graph().keyframe(m.keyframe);
    const auto align = alignment_ ? ctx_->graph().variable_value(*alignment_) : std::nullopt;
    if (!kf || !align) return true;
    const Eigen::Vector3d v = Eigen::AngleAxisd((*align)[0], Eigen::Vector3d::UnitZ()) * kf->velocity;
    return recent_.agrees(m.fix, v, o_.prediction_growth, o_.gate_chi2);
  }

  // Yaw from the direction travelled in both frames, translation from the first pair.
  void initialise_alignment() {
    const auto a = ctx_->graph().keyframe(waiting_.front().keyframe), b = ctx_->graph().keyframe(waiting_.back().keyframe);
    if (!a || !b) return;
    const Eigen::Vector3d dw = b->position - a->position, de = waiting_.back().fix.enu - waiting_.front().fix.enu;
    const double yaw = std::atan2(de.y(), de.x()) - std::atan2(dw.y(), dw.x());
    const Eigen::Vector3d t = waiting_.front().fix.enu - Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * a->position;
    Transaction tx = ctx_->transaction();
    tx.set_variable_value(*alignment_, {yaw, t.x(), t.y(), t.z()});
    ctx_->submit(tx);
    Transaction global = ctx_->pose_graph_transaction();
    global.set_variable_value(*global_alignment_, {yaw, t.x(), t.y(), t.z()});
    ctx_->submit_to_pose_graph(global);
    aligned_ = true;
    ctx_->diagnostics().count("aligned");
  }

  // The fix's squared Mahalanobis distance from the estimate's prediction; empty without an estimate.
  std::optional<double> innovation(const Match& m) const {
    const auto kf = ctx_->graph().keyframe(m.keyframe);
    const auto align = ctx_->graph().variable_value(*alignment_);
    if (!kf || !align) return std::nullopt;
    const Eigen::Vector3d p = kf->position + kf->velocity * m.dt;
    const Eigen::Vector3d predicted =
        Eigen::AngleAxisd((*align)[0], Eigen::Vector3d::UnitZ()) * p + Eigen::Vector3d((*align)[1], (*align)[2], (*align)[3]);
    const Eigen::Vector3d r = m.fix.enu - predicted;
    // The prediction is only as good as the time since a fix last corrected it, so the gate widens meanwhile
    // and a rejected outlier cannot lock the gate against the good fixes after it.
    const double sigma = o_.prediction_sigma + o_.prediction_growth * to_seconds(m.fix.stamp - last_accepted_);
    const Eigen::Matrix3d S = m.fix.cov + sigma * sigma * Eigen::Matrix3d::Identity();
    return r.dot(S.ldlt().solve(r));
  }

  bool passes_gate(const Match& m) {
    const auto d2 = innovation(m);
    if (!d2) return false;
    if (*d2 <= o_.gate_chi2) {
      rejected_in_a_row_ = 0;
      return true;
    }
    ctx_->diagnostics().count("rejected_gate");
    if (++rejected_in_a_row_ < o_.max_rejections) {
      outcome(m.fix.stamp, true);
      return false;
    }
    // Either the fixes or the estimate went wrong for a while. Rejecting forever would leave the estimate to
    // drift, so the fixes get the benefit of the doubt until the estimate has settled on them again.
    ctx_->diagnostics().warn("gate_reset", "GPS gate reset after " + std::to_string(rejected_in_a_row_) +
                                               " rejected fixes in a row at t=" + std::to_string(to_seconds(m.fix.stamp)));
    ctx_->diagnostics().count("gate_resets");
    rejected_in_a_row_ = 0;
    ungated_left_ = o_.gate_after - 1;
    unsettled_ = true;
    return true;
  }

  void add(const Match& m) {
    const std::shared_ptr<ceres::CostFunction> cost(GpsPositionFactor::create(m.fix.enu, m.fix.cov, m.dt));
    Transaction tx = ctx_->transaction();
    tx.add_factor("gps", cost,
                  {VariableRef::keyframe(m.keyframe, StateBlock::Position),
                   VariableRef::keyframe(m.keyframe, StateBlock::Velocity), VariableRef::variable(*alignment_)});
    ctx_->submit(tx);
    // The pose graph has no velocities: the lever from the keyframe to the fix uses the window's, held fixed.
    if (const auto kf = ctx_->graph().keyframe(m.keyframe)) {
      Transaction global = ctx_->pose_graph_transaction();
      const VariableId v = global.add_variable("gps.velocity", {kf->velocity.x(), kf->velocity.y(), kf->velocity.z()});
      global.set_constant(VariableRef::variable(v), true);
      global.add_factor("gps", cost,
                        {VariableRef::keyframe(m.keyframe, StateBlock::Position), VariableRef::variable(v),
                         VariableRef::variable(*global_alignment_)});
      ctx_->submit_to_pose_graph(global);
    }
    ctx_->diagnostics().count("accepted");
    outcome(m.fix.stamp, false);
    last_accepted_ = m.fix.stamp;
    if (++accepted_ % o_.global_every == 0) ctx_->request_global_optimization();
  }

  void outcome(Timestamp stamp, bool rejected) {
    latest_outcome_ = std::max(latest_outcome_, stamp);  // spikes are decided a fix later than they arrive
    const std::optional<bool> high = rejections_.decide(rejected);
    if (!high) return;
    ctx_->diagnostics().episode("fixes_rejected", latest_outcome_, *high,
                                std::to_string(rejections_.rejected()) + " of the last " +
                                    std::to_string(RejectionShare::kWindow) +
                                    " fixes rejected (multipath, or the estimate drifted from the fixes)");
  }

  PluginContext* ctx_ = nullptr;
  GpsOptions o_;
  RejectionShare rejections_;
  Timestamp latest_outcome_ = 0;
  Timestamp last_accepted_ = 0;
  std::int64_t accepted_ = 0, rejected_in_a_row_ = 0;
  std::int64_t ungated_left_ = 0;  // fixes still to accept without the gate
  bool unsettled_ = false;         // the ungated count is spent but the estimate is still off the fixes
  bool world_is_enu_ = false, aligned_ = false;
  std::optional<GeographicLib::LocalCartesian> origin_;
  std::optional<SpikeFilter> spikes_;
  std::optional<VariableId> alignment_, global_alignment_;  // in the window's graph, in the pose graph
  std::deque<KeyframeEvent> keyframes_;
  std::deque<Fix> pending_;
  std::vector<Match> waiting_;
  RecentFixes recent_;  // accepted or not
};

}  // namespace
}  // namespace lvio::gps

LVIO_EXPORT_PLUGIN(lvio::gps::GpsPlugin, "gps")
