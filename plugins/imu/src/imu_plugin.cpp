// The IMU plugin: preintegration factors between keyframes (family "imu"), a gravity-direction variable, the
// three-step visual-inertial initialization, re-initialization after an IMU gap, bias-triggered re-integration,
// and the pose prediction other plugins ask for through the core.
#include <ceres/sphere_manifold.h>

#include <cmath>
#include <deque>
#include <optional>

#include "bias_prior_factor.hpp"
#include "imu_preintegration_factor.hpp"
#include "imu_samples.hpp"
#include "initializer.hpp"
#include "lvio/param_table.hpp"
#include "lvio/plugin.hpp"
#include "pose_predictor.hpp"

namespace lvio::imu {
namespace {

struct Link {  // one keyframe interval, preintegrated
  KeyframeId i, j;
  std::shared_ptr<Preintegration> pre;
};

struct FactorRecord {
  FactorId id;
  Link link;
};

struct ImuOptions {
  enum class NoiseFrom { Calibration, Params } noise_from = NoiseFrom::Calibration;
  NoiseDensities noise;  // KITTI's OXTS values
  InitSettings init;
  double max_gap = 0.5;             // s
  double max_extrapolation = 0.02;  // s
  std::size_t init_keyframes = 10;
  std::int64_t init_retry_keyframes = 3;
  double repropagate_accel_bias = 0.1;   // m/s²
  double repropagate_gyro_bias = 0.01;  // rad/s
};

const ParamTable<ImuOptions>& table() {
  using O = ImuOptions;
  using F = O&;
  static const ParamTable<O> t =
      ParamTable<O>()
          .choice("noise_from", &O::noise_from,
                  "noise densities from the channel's calibration when it has them, or always from the params",
                  std::vector<std::pair<std::string, O::NoiseFrom>>{{"calibration", O::NoiseFrom::Calibration},
                                                                    {"params", O::NoiseFrom::Params}})
          .real("acc_n", [](F o) -> double& { return o.noise.acc_n; }, "m/s²/√Hz", "accelerometer noise density (KITTI value)", 1e-9, 100)
          .real("gyr_n", [](F o) -> double& { return o.noise.gyr_n; }, "rad/s/√Hz", "gyroscope noise density (KITTI value)", 1e-9, 100)
          .real("acc_w", [](F o) -> double& { return o.noise.acc_w; }, "m/s³/√Hz", "accelerometer bias random walk (KITTI value)",
                1e-12, 100)
          .real("gyr_w", [](F o) -> double& { return o.noise.gyr_w; }, "rad/s²/√Hz", "gyroscope bias random walk (KITTI value)",
                1e-12, 100)
          .real("gravity", [](F o) -> double& { return o.init.gravity_magnitude; }, "m/s²", "gravity magnitude", 9.7, 9.9)
          .real("max_gap", &O::max_gap, "s", "a longer silence between samples is an interruption: re-initialize", 1e-3, 1e3)
          .real("max_extrapolation", &O::max_extrapolation, "s",
                "how far past the last sample a pose is predicted (holding that sample); further is declined", 0, 1)
          .integer("init_keyframes", &O::init_keyframes, "keyframes", "window of the initialization", 3, 1000)
          .integer("init_retry_keyframes", &O::init_retry_keyframes, "keyframes",
                   "new keyframes before a failed initialization retries", 1, 1000)
          .real("init_accel_bias_sigma", [](F o) -> double& { return o.init.accel_bias_sigma; }, "m/s²",
                "prior on the accelerometer bias at initialization", 1e-6, 100)
          .real("init_gyro_bias_sigma", [](F o) -> double& { return o.init.gyro_bias_sigma; }, "rad/s",
                "prior on the gyroscope bias at initialization", 1e-6, 100)
          .real("init_max_accel_residual", [](F o) -> double& { return o.init.max_accel_residual; }, "m/s²",
                "largest RMS IMU-vs-vision acceleration mismatch accepted", 1e-6, 100)
          .real("init_min_excitation", [](F o) -> double& { return o.init.min_excitation; }, "m/s²",
                "smallest spread of the specific force accepted while moving (standstill is exempt)", 0, 100)
          .real("standstill_translation", [](F o) -> double& { return o.init.standstill_translation; }, "m",
                "largest keyframe motion still called standstill", 0, 10)
          .real("standstill_rotation", [](F o) -> double& { return o.init.standstill_rotation; }, "rad",
                "largest keyframe rotation still called standstill", 0, 3)
          .real("repropagate_accel_bias", &O::repropagate_accel_bias, "m/s²",
                "accelerometer bias change that triggers re-integration", 0, 100)
          .real("repropagate_gyro_bias", &O::repropagate_gyro_bias, "rad/s",
                "gyroscope bias change that triggers re-integration", 0, 100);
  return t;
}

class ImuPlugin final : public Plugin {
 public:
  static PluginSpec spec() {
    PluginSpec s;
    s.description = "IMU preintegration factors between keyframes, visual-inertial initialization and pose prediction.";
    s.channels = {{"imu", "imu", "specific force (gravity included) and angular rate in the IMU frame"}};
    s.params = table().specs();
    return s;
  }

  void configure(PluginContext& ctx, const Params& p) override {
    ctx_ = &ctx;
    channel_ = ctx.channel("imu");
    const ImuOptions o = table().fill(p);
    noise_ = o.noise;
    try {
      const ChannelCalibration& cal = ctx.calibration(channel_);
      R_body_imu_ = cal.T_body_sensor.rotation();
      const auto& n = cal.imu;
      if (o.noise_from == ImuOptions::NoiseFrom::Calibration && n && n->accel_noise_density > 0 &&
          n->gyro_noise_density > 0 && n->accel_random_walk > 0 && n->gyro_random_walk > 0)
        noise_ = {n->accel_noise_density, n->gyro_noise_density, n->accel_random_walk, n->gyro_random_walk};
    } catch (const std::out_of_range&) {
      ctx.diagnostics().warn("calibration", "no calibration for '" + channel_ +
                                                "': IMU taken as the body frame, noise from the params");
    }
    init_ = o.init;
    max_gap_ = from_seconds(o.max_gap);
    max_extrapolation_ = from_seconds(o.max_extrapolation);
    init_keyframes_ = o.init_keyframes;
    retry_after_ = o.init_retry_keyframes;
    reprop_ba_ = o.repropagate_accel_bias;
    reprop_bg_ = o.repropagate_gyro_bias;
    FamilyOptions family;  // no robust loss: the IMU has no outliers a kernel should hide
    ctx.register_family("imu", family);
    ctx.subscribe(channel_, [this](const Measurement& m) { on_sample(m); });
  }

  void on_keyframe(const KeyframeEvent& ev) override {
    pending_.push_back(ev);
    process_pending();
    // Its factor needs the samples up to the keyframe's stamp: the solve waits for them.
    if (!pending_.empty() && pending_.back().id == ev.id) ctx_->defer_answer(ev.id);
  }

  void on_optimized(const OptimizationEvent& ev) override {
    if (!initialized_ || ev.global || !ev.report.snapshot) return;
    ScopedTimer timer(ctx_->diagnostics(), "repropagate");
    Transaction tx = ctx_->transaction();
    for (auto& rec : factors_) {
      const KeyframeState* kf = ev.report.snapshot->keyframe(rec.link.i);
      if (!kf) continue;  // not in this solve: its biases did not move
      const Preintegration& pre = *rec.link.pre;
      if ((kf->accel_bias - pre.linearized_ba()).norm() <= reprop_ba_ &&
          (kf->gyro_bias - pre.linearized_bg()).norm() <= reprop_bg_)
        continue;
      // The factor in the graph is shared with a solve that may be running: replace it, never mutate it.
      auto fresh = std::make_shared<Preintegration>(pre);
      fresh->repropagate(kf->accel_bias, kf->gyro_bias);
      tx.remove_factor(rec.id);
      rec.link.pre = fresh;
      rec.id = add_factor(rec.link, tx);
      ctx_->diagnostics().count("repropagations");
    }
    ctx_->submit(tx);
  }

 private:
  void on_sample(const Measurement& m) {
    const auto* s = std::get_if<ImuSample>(&m.payload);
    // The core drops these already; a plugin that integrates them would be poisoned for good, so check again.
    if (!s || !s->accel.allFinite() || !s->gyro.allFinite() || (!samples_.empty() && m.stamp <= samples_.back().t)) {
      ctx_->diagnostics().count("dropped_samples");
      return;
    }
    if (!samples_.empty() && m.stamp - samples_.back().t > max_gap_) on_gap(m.stamp);
    const StampedSample body{m.stamp, R_body_imu_ * s->accel, R_body_imu_ * s->gyro};
    samples_.push_back(body);
    if (samples_.size() == 1) segment_start_ = m.stamp;
    if (predictor_) predictor_->add_sample(body);
    ctx_->diagnostics().count("samples");
    process_pending();
    trim();
  }

  // No factor may span an interruption: the chain restarts after it and the initialization runs again.
  void on_gap(Timestamp resume) {
    ctx_->diagnostics().count("gaps");
    ctx_->diagnostics().warn("gap", "IMU silent for " + std::to_string(to_seconds(resume - samples_.back().t)) +
                                        " s at t=" + std::to_string(to_seconds(samples_.back().t)) +
                                        ": re-initializing");
    while (!pending_.empty() && pending_.front().stamp < resume) {
      ctx_->diagnostics().count("unlinked_keyframes");
      answer_without_factor(pending_.front().id);
      pending_.pop_front();
    }
    samples_.clear();
    last_kf_.reset();
    window_.clear();
    factors_.clear();
    if (initialized_) {
      initialized_ = false;
      ctx_->provide_pose_prediction(nullptr);
      predictor_.reset();
      ctx_->diagnostics().set_health(Health::Degraded, "IMU interrupted: waiting for re-initialization");
    }
  }

  void process_pending() {
    while (!pending_.empty() && !samples_.empty() && pending_.front().stamp <= samples_.back().t) {
      Transaction tx = ctx_->transaction();
      tx.answer(pending_.front().id);
      handle_keyframe(pending_.front(), tx);
      pending_.pop_front();
      ctx_->submit(tx);
      after_submit();
    }
  }

  void answer_without_factor(KeyframeId id) {
    Transaction tx = ctx_->transaction();
    tx.answer(id);
    ctx_->submit(tx);
  }

  // Samples before the last processed keyframe are needed no more (one is kept to interpolate its stamp).
  void trim() {
    if (!last_kf_) return;
    while (samples_.size() > 1 && samples_[1].t <= last_kf_->stamp) samples_.pop_front();
  }

  void handle_keyframe(const KeyframeEvent& ev, Transaction& tx) {
    if (ev.stamp < segment_start_ || !last_kf_) {  // the first keyframe of a segment only opens the chain
      if (ev.stamp >= segment_start_) last_kf_ = ev;
      return;
    }
    const KeyframeEvent prev = *last_kf_;
    last_kf_ = ev;
    const auto ki = ctx_->graph().keyframe(prev.id);
    if (!ki || ev.stamp <= prev.stamp) return;
    std::optional<Preintegration> pre;
    {
      ScopedTimer timer(ctx_->diagnostics(), "preintegrate");
      pre = preintegrate(samples_, prev.stamp, ev.stamp, initialized_ ? ki->accel_bias : Eigen::Vector3d::Zero(),
                         initialized_ ? ki->gyro_bias : Eigen::Vector3d::Zero(), noise_);
    }
    if (!pre) return ctx_->diagnostics().count("unlinked_keyframes");
    Link link{prev.id, ev.id, std::make_shared<Preintegration>(std::move(*pre))};
    if (!initialized_) {
      window_.push_back(link);
      ++links_since_attempt_;
      return try_initialize(tx);
    }
    remember(link, add_factor(link, tx));
    propagate_into(link, tx);
    rebase_ = {ev.id, ev.stamp};
  }

  // What reads the graph's new values waits until the transaction is in.
  void after_submit() {
    if (handed_over_) {
      handed_over_ = false;
      start_predicting();
    }
    if (rebase_.first != 0 && predictor_) predictor_->rebase(rebase_.first, rebase_.second);
    rebase_ = {0, 0};
  }

  // Step 3 of the initialization hands this state to the VIO; afterwards every new keyframe starts from the
  // IMU's propagation of velocity and biases (the pose stays the vision's).
  void propagate_into(const Link& link, Transaction& tx) {
    const auto si = ctx_->graph().keyframe(link.i);
    auto sj = ctx_->graph().keyframe(link.j);
    if (!si || !sj) return;
    const NavState e = link.pre->predict({si->rotation, si->position, si->velocity}, si->accel_bias, si->gyro_bias,
                                         gravity());
    sj->velocity = e.v;
    sj->accel_bias = si->accel_bias;
    sj->gyro_bias = si->gyro_bias;
    tx.set_keyframe_state(*sj);
  }

  void try_initialize(Transaction& tx) {
    while (window_.size() + 1 > init_keyframes_) window_.pop_front();
    if (window_.size() + 1 < init_keyframes_) return;
    if (attempts_ > 0 && links_since_attempt_ < retry_after_) return;
    ++attempts_;
    links_since_attempt_ = 0;
    ctx_->diagnostics().count("init_attempts");
    std::vector<InitKeyframe> kfs;
    std::vector<Preintegration> pres;
    for (std::size_t k = 0; k <= window_.size(); ++k) {
      const auto s = ctx_->graph().keyframe(k < window_.size() ? window_[k].i : window_.back().j);
      if (!s) {  // a keyframe was removed under us: start collecting again
        window_.clear();
        return;
      }
      kfs.push_back({s->stamp, s->rotation, s->position});
      if (k < window_.size()) pres.push_back(*window_[k].pre);
    }
    InitResult r;
    {
      ScopedTimer timer(ctx_->diagnostics(), "initialization");
      r = initialize(kfs, std::move(pres), init_);
    }
    if (!r.ok) {
      ctx_->diagnostics().count("init_failures");
      ctx_->diagnostics().warn("init", "initialization attempt " + std::to_string(attempts_) + " failed: " + r.reason +
                                           "; retrying after " + std::to_string(retry_after_) + " more keyframes");
      return;
    }
    hand_over(r, tx);
  }

  void hand_over(const InitResult& r, Transaction& tx) {
    const FactorGraph& g = ctx_->graph();
    const Eigen::Vector3d dir = r.gravity.normalized();
    if (!gravity_) {
      gravity_ = tx.add_variable("imu.gravity_direction", {dir.x(), dir.y(), dir.z()},
                                 std::make_shared<ceres::SphereManifold<3>>(), WorldFrame::Direction);
    } else {
      tx.set_variable_value(*gravity_, {dir.x(), dir.y(), dir.z()});
    }
    for (std::size_t k = 0; k <= window_.size(); ++k) {
      auto s = g.keyframe(k < window_.size() ? window_[k].i : window_.back().j);
      if (!s) continue;
      s->velocity = r.velocities[k];
      s->accel_bias = r.accel_biases[k];
      s->gyro_bias = r.gyro_biases[k];
      tx.set_keyframe_state(*s);
    }
    for (std::size_t k = 0; k < window_.size(); ++k) {
      Link link{window_[k].i, window_[k].j, std::make_shared<Preintegration>(r.preintegrations[k])};
      remember(link, add_factor(link, tx));
    }
    // The initializer's bias priors stay in the graph, on its first keyframe. Without them nothing holds the
    // accelerometer bias apart from the gravity direction it is confounded with: tight solves walked it from the
    // initializer's 0.05 to 1-1.5 m/s² on the simulator (true 0.03), which the IMU's bridge of a camera outage then
    // integrated into metres. The random walk carries the priors along the window.
    const KeyframeId first = window_.front().i;
    tx.add_factor("imu", std::make_shared<BiasPriorFactor>(Eigen::Vector3d::Zero(), init_.accel_bias_sigma),
                  {VariableRef::keyframe(first, StateBlock::AccelBias)});
    tx.add_factor("imu", std::make_shared<BiasPriorFactor>(Eigen::Vector3d::Zero(), init_.gyro_bias_sigma),
                  {VariableRef::keyframe(first, StateBlock::GyroBias)});
    initialized_ = true;
    handed_over_ = true;
    ctx_->diagnostics().count("initialized");
    ctx_->diagnostics().set_health(Health::Ok, "");
    rebase_ = {window_.back().j, last_kf_->stamp};
    window_.clear();
  }

  // Once the initialization's transaction is in: the predictor reads gravity and the keyframes from the graph.
  void start_predicting() {
    predictor_ = std::make_shared<PosePredictor>(ctx_->graph(), *gravity_, init_.gravity_magnitude, max_extrapolation_);
    for (const auto& s : samples_) predictor_->add_sample(s);
    std::shared_ptr<PosePredictor> pred = predictor_;
    ctx_->provide_pose_prediction([pred](Timestamp t) { return pred->predict(t); });
  }

  FactorId add_factor(const Link& link, Transaction& tx) {
    const auto kf = [](KeyframeId id, StateBlock b) { return VariableRef::keyframe(id, b); };
    using SB = StateBlock;
    return tx.add_factor(
        "imu", std::make_shared<ImuPreintegrationFactor>(link.pre, init_.gravity_magnitude),
        {kf(link.i, SB::Rotation), kf(link.i, SB::Position), kf(link.i, SB::Velocity), kf(link.i, SB::AccelBias),
         kf(link.i, SB::GyroBias), kf(link.j, SB::Rotation), kf(link.j, SB::Position), kf(link.j, SB::Velocity),
         kf(link.j, SB::AccelBias), kf(link.j, SB::GyroBias), VariableRef::variable(*gravity_)});
  }

  // Only factors whose first keyframe can still be free in a local solve are worth re-integrating.
  void remember(const Link& link, FactorId id) {
    ctx_->diagnostics().count("factors");
    factors_.push_back({id, link});
    while (factors_.size() > static_cast<std::size_t>(ctx_->graph().settings().window_size) + 2) factors_.pop_front();
  }

  Eigen::Vector3d gravity() const {
    const auto d = ctx_->graph().variable_value(*gravity_);
    return init_.gravity_magnitude * Eigen::Vector3d((*d)[0], (*d)[1], (*d)[2]);
  }

  PluginContext* ctx_ = nullptr;
  std::string channel_;
  NoiseDensities noise_;
  InitSettings init_;
  Eigen::Matrix3d R_body_imu_ = Eigen::Matrix3d::Identity();
  Timestamp max_gap_ = 0, max_extrapolation_ = 0, segment_start_ = 0;
  std::size_t init_keyframes_ = 0;  // these from the params (ImuOptions)
  std::int64_t retry_after_ = 0, attempts_ = 0, links_since_attempt_ = 0;
  double reprop_ba_ = 0, reprop_bg_ = 0;
  bool initialized_ = false;
  std::deque<StampedSample> samples_;
  std::deque<KeyframeEvent> pending_;
  std::optional<KeyframeEvent> last_kf_;
  std::deque<Link> window_;
  std::deque<FactorRecord> factors_;
  std::optional<VariableId> gravity_;
  std::shared_ptr<PosePredictor> predictor_;
  bool handed_over_ = false;                        // initialized by the transaction being built
  std::pair<KeyframeId, Timestamp> rebase_{0, 0};  // the predictor's next base, once that transaction is in
};

}  // namespace
}  // namespace lvio::imu

LVIO_EXPORT_PLUGIN(lvio::imu::ImuPlugin, "imu")
