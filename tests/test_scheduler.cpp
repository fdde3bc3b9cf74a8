#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "lvio/host/scheduler.hpp"
#include "test_helpers.hpp"

namespace {
using namespace lvio;
using test::channels_spec;
using test::ListSource;
using test::Recorder;
using test::tick;
constexpr Timestamp ms = 1'000'000;

SchedulerSettings mode(bool deterministic, double rate = 0) {
  SchedulerSettings s;
  s.deterministic = deterministic;
  s.rate = rate;
  return s;
}

class SchedulerModes : public ::testing::TestWithParam<bool> {};

TEST_P(SchedulerModes, MergesSourcesInTimestampOrder) {
  FactorGraph graph;
  Scheduler sched(graph, mode(GetParam()));
  std::vector<MeasurementPtr> a, b, c;
  for (int i = 0; i < 50; ++i) {
    a.push_back(tick("a", i * 10 * ms));
    b.push_back(tick("b", i * 7 * ms + 3 * ms));
    c.push_back(tick("c", i * 13 * ms + 1 * ms));
  }
  sched.add_source("sa", std::make_shared<ListSource>(a), channels_spec({"a"}), {});
  sched.add_source("sb", std::make_shared<ListSource>(b), channels_spec({"b"}), {});
  sched.add_source("sc", std::make_shared<ListSource>(c), channels_spec({"c"}), {});
  auto rec = std::make_shared<Recorder>(std::vector<std::string>{"a", "b", "c"});
  sched.add_plugin("rec", rec, {}, {});
  const auto stats = sched.run();
  ASSERT_EQ(rec->seen.size(), 150u);
  EXPECT_EQ(stats.measurements, 150u);
  for (std::size_t i = 1; i < rec->seen.size(); ++i)
    EXPECT_LE(rec->seen[i - 1].second, rec->seen[i].second) << "at " << i;
}

TEST_P(SchedulerModes, ChannelMappingRoutesToTheRightSubscriber) {
  FactorGraph graph;
  Scheduler sched(graph, mode(GetParam()));
  sched.add_source("s", std::make_shared<ListSource>(std::vector<MeasurementPtr>{tick("cam_left", 1), tick("imu0", 2)}),
                   channels_spec({"cam_left", "imu0"}), {});
  auto rec = std::make_shared<Recorder>(std::vector<std::string>{"imu0"});
  sched.add_plugin("rec", rec, {}, {});
  sched.run();
  ASSERT_EQ(rec->seen.size(), 1u);
  EXPECT_EQ(rec->seen[0].first, "imu0");
}

TEST_P(SchedulerModes, BackInTimeAndInvalidSamplesAreDroppedWithAWarning) {
  FactorGraph graph;
  Scheduler sched(graph, mode(GetParam()));
  auto nan_imu = std::make_shared<Measurement>(
      Measurement{40 * ms, "imu", ImuSample{Eigen::Vector3d(0, 0, std::nan("")), Eigen::Vector3d::Zero()}});
  auto good_imu = std::make_shared<Measurement>(Measurement{50 * ms, "imu", ImuSample{}});
  sched.add_source("s",
                   std::make_shared<ListSource>(std::vector<MeasurementPtr>{tick("imu", 10 * ms), tick("imu", 20 * ms),
                                                                            tick("imu", 15 * ms), nan_imu, good_imu}),
                   channels_spec({"imu"}), {});
  auto rec = std::make_shared<Recorder>(std::vector<std::string>{"imu"});
  sched.add_plugin("rec", rec, {}, {});
  const auto stats = sched.run();
  EXPECT_EQ(rec->seen.size(), 3u);
  EXPECT_EQ(stats.rejected, 2u);
  const auto w = sched.warnings().entries();
  ASSERT_TRUE(w.count("stream.imu.back_in_time"));
  EXPECT_NE(w.at("stream.imu.back_in_time").first_message.find("jumps back in time at t=0.015"), std::string::npos);
  ASSERT_TRUE(w.count("stream.imu.invalid"));
  EXPECT_NE(w.at("stream.imu.invalid").first_message.find("non-finite IMU sample"), std::string::npos);
}

TEST_P(SchedulerModes, SilentSensorIsWarnedAndTheRunGoesOn) {
  FactorGraph graph;
  Scheduler sched(graph, mode(GetParam()));
  std::vector<MeasurementPtr> cam, imu;
  for (int i = 0; i < 50; ++i) cam.push_back(tick("cam", i * 100 * ms));  // 5 s of camera
  for (int i = 0; i < 100; ++i) imu.push_back(tick("imu", i * 10 * ms));  // IMU dies after 1 s
  sched.add_source("cam", std::make_shared<ListSource>(cam), channels_spec({"cam"}), {});
  sched.add_source("imu", std::make_shared<ListSource>(imu), channels_spec({"imu"}), {});
  auto rec = std::make_shared<Recorder>(std::vector<std::string>{"cam", "imu"});
  sched.add_plugin("rec", rec, {}, {});
  sched.run();
  EXPECT_EQ(rec->seen.size(), 150u);
  const auto w = sched.warnings().entries();
  ASSERT_TRUE(w.count("stream.imu.silent"));
  EXPECT_EQ(w.at("stream.imu.silent").count, 1);
  EXPECT_EQ(w.count("stream.cam.silent"), 0u);
}

// Throws on its third message.
class Fragile final : public Plugin {
 public:
  void configure(PluginContext& ctx, const Params&) override {
    ctx.subscribe("a", [this](const Measurement&) {
      if (++calls == 3) throw std::runtime_error("bad frame");
    });
  }
  std::atomic<int> calls{0};
};

TEST_P(SchedulerModes, AFailingPluginIsDisabledNotTheProcess) {
  FactorGraph graph;
  Scheduler sched(graph, mode(GetParam()));
  std::vector<MeasurementPtr> a;
  for (int i = 0; i < 10; ++i) a.push_back(tick("a", (i + 1) * ms));
  sched.add_source("s", std::make_shared<ListSource>(a), channels_spec({"a"}), {});
  auto fragile = std::make_shared<Fragile>();
  auto rec = std::make_shared<Recorder>(std::vector<std::string>{"a"});
  sched.add_plugin("fragile", fragile, {}, {});
  sched.add_plugin("rec", rec, {}, {});
  sched.run();
  EXPECT_EQ(fragile->calls.load(), 3);
  EXPECT_EQ(rec->seen.size(), 10u);
  const auto diags = sched.diagnostics();
  const auto it = std::find_if(diags.begin(), diags.end(), [](auto* d) { return d->owner() == "fragile"; });
  ASSERT_NE(it, diags.end());
  EXPECT_EQ((*it)->health(), Health::Failed);
  EXPECT_EQ((*it)->health_reason(), "bad frame");
}

// Each message makes a keyframe with a position prior; records the solves it is told about.
class KeyframeMaker final : public Plugin {
 public:
  void configure(PluginContext& ctx, const Params&) override {
    ctx_ = &ctx;
    ctx.register_family("prior", {});
    ctx.subscribe("a", [this](const Measurement& m) {
      KeyframeState s;
      s.stamp = m.stamp;
      Transaction tx = ctx_->transaction();
      const auto id = tx.add_keyframe(s);
      tx.add_factor("prior",
                    test::position_prior(static_cast<double>(m.stamp / ms)),
                    {VariableRef::keyframe(id, StateBlock::Position)});
      ctx_->submit(tx);
      ctx_->report_frame_pose(m.stamp, ctx_->graph().keyframe(id)->pose());
    });
    // The worker counts keyframe events handed over from on_keyframe.
    wake_ = ctx.spawn_worker("counter", [this] {
      if (pending_ == 0) return false;
      --pending_;
      ++worker_steps;
      return pending_ > 0;
    });
  }
  void on_keyframe(const KeyframeEvent&) override {
    ++pending_;
    wake_();
  }
  void on_optimized(const OptimizationEvent& ev) override {
    if (!ev.global) ++solves_seen;
  }
  std::atomic<int> solves_seen{0}, worker_steps{0};

 private:
  PluginContext* ctx_ = nullptr;
  std::function<void()> wake_;
  std::atomic<int> pending_{0};
};

TEST_P(SchedulerModes, KeyframesTriggerLocalSolvesAndWorkersRun) {
  SolverSettings ss;
  ss.anchor_first_keyframe = false;
  FactorGraph graph(ss);
  Scheduler sched(graph, mode(GetParam()));
  std::vector<MeasurementPtr> a;
  for (int i = 1; i <= 20; ++i) a.push_back(tick("a", i * ms));
  sched.add_source("s", std::make_shared<ListSource>(a), channels_spec({"a"}), {});
  auto maker = std::make_shared<KeyframeMaker>();
  sched.add_plugin("maker", maker, {}, {});
  const auto stats = sched.run();
  EXPECT_EQ(stats.keyframes, 20u);
  EXPECT_EQ(maker->worker_steps.load(), 20);
  EXPECT_GE(stats.local_solves, 1u);
  EXPECT_EQ(maker->solves_seen.load(), static_cast<int>(stats.local_solves));
  if (GetParam()) {
    EXPECT_EQ(stats.local_solves, 20u) << "deterministic mode solves after every keyframe";
  }
  // Every frame follows its keyframe's solved position.
  ASSERT_EQ(stats.trajectory.size(), 20u);
  for (const auto& p : stats.trajectory) EXPECT_NEAR(p.pose.translation().x(), static_cast<double>(p.stamp / ms), 1e-6);
}

// Re-publishes every tick on its output channel and offers a prediction: what the stereo and IMU plugins do.
class Relay final : public Plugin {
 public:
  static PluginSpec spec() {
    PluginSpec s;
    s.channels = {{"in", "CustomData", "ticks"}, {"out", "CustomData", "relayed ticks", true}};
    return s;
  }
  void configure(PluginContext& ctx, const Params&) override {
    ctx.subscribe(ctx.channel("in"), [&ctx](const Measurement& m) {
      ctx.publish(std::make_shared<Measurement>(Measurement{m.stamp, ctx.channel("out"), CustomData{"tick", {}}}));
    });
    ctx.provide_pose_prediction([](Timestamp t) -> std::optional<Eigen::Isometry3d> {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation().x() = to_seconds(t);
      return T;
    });
  }
};

// Reads the relayed channel and asks for predictions.
class Asker final : public Plugin {
 public:
  void configure(PluginContext& ctx, const Params&) override {
    ctx.subscribe("relayed", [this, &ctx](const Measurement& m) {
      stamps.push_back(m.stamp);
      if (auto T = ctx.predict_pose(m.stamp)) predicted.push_back(T->translation().x());
    });
  }
  std::vector<Timestamp> stamps;
  std::vector<double> predicted;
};

TEST_P(SchedulerModes, PluginOutputsReachSubscribersAndPredictionsAreShared) {
  FactorGraph graph;
  Scheduler sched(graph, mode(GetParam()));
  std::vector<MeasurementPtr> ticks;
  for (int i = 1; i <= 30; ++i) ticks.push_back(tick("a", i * 100 * ms));
  sched.add_source("s", std::make_shared<ListSource>(ticks), channels_spec({"a"}), {});
  auto asker = std::make_shared<Asker>();
  sched.add_plugin("asker", asker, {}, {});  // registered first: it must not depend on plugin order
  sched.add_plugin("relay", std::make_shared<Relay>(), Relay::spec(), {}, {{"in", "a"}, {"out", "relayed"}});
  sched.run();
  ASSERT_EQ(asker->stamps.size(), 30u);
  for (std::size_t i = 0; i < 30; ++i) EXPECT_EQ(asker->stamps[i], static_cast<Timestamp>(i + 1) * 100 * ms);
  ASSERT_EQ(asker->predicted.size(), 30u);
  EXPECT_DOUBLE_EQ(asker->predicted.back(), 3.0);
}

// Reports a frame per "cam" message and also reads "scan" (as the stereo plugin reads the lidar's sweeps for
// depth); predicts x = t.
class CamTracker final : public Plugin {
 public:
  void configure(PluginContext& ctx, const Params&) override {
    ctx.subscribe("cam", [&ctx](const Measurement& m) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation().x() = to_seconds(m.stamp);
      ctx.report_frame_pose(m.stamp, T);
    });
    ctx.subscribe("scan", [](const Measurement&) {});
    ctx.provide_pose_prediction([](Timestamp t) -> std::optional<Eigen::Isometry3d> {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation().x() = to_seconds(t);
      return T;
    });
  }
};

TEST_P(SchedulerModes, AnOutageOfTheFramesInputIsPredictedWhateverElseTheirPluginReads) {
  FactorGraph graph;
  Scheduler sched(graph, mode(GetParam()));
  std::vector<MeasurementPtr> cam, scan;
  for (int i = 1; i <= 30; ++i) {
    if (i < 10 || i > 14) cam.push_back(tick("cam", i * 100 * ms));  // 1.0-1.4 s missing
    scan.push_back(tick("scan", i * 100 * ms + 5 * ms));
  }
  sched.add_source("c", std::make_shared<ListSource>(cam), channels_spec({"cam"}), {});
  sched.add_source("l", std::make_shared<ListSource>(scan), channels_spec({"scan"}), {});
  sched.add_plugin("tracker", std::make_shared<CamTracker>(), channels_spec({"cam", "scan"}), {});
  const auto stats = sched.run();
  ASSERT_EQ(stats.trajectory.size(), 30u);
  ASSERT_EQ(stats.predicted.size(), 1u);
  EXPECT_EQ(stats.predicted[0].first, 1000 * ms);
  EXPECT_EQ(stats.predicted[0].frames, 5u);
}

TEST(Scheduler, PublishingOnAChannelThatIsNotAnOutputFailsThePluginNotTheRun) {
  class Rogue final : public Plugin {
   public:
    void configure(PluginContext& ctx, const Params&) override {
      ctx.subscribe("a", [&ctx](const Measurement& m) {
        ctx.publish(std::make_shared<Measurement>(Measurement{m.stamp, "a", CustomData{}}));
      });
    }
  };
  FactorGraph graph;
  Scheduler sched(graph, mode(true));
  sched.add_source("s", std::make_shared<ListSource>(std::vector<MeasurementPtr>{tick("a", ms), tick("a", 2 * ms)}),
                   channels_spec({"a"}), {});
  sched.add_plugin("rogue", std::make_shared<Rogue>(), channels_spec({"a"}), {});
  auto rec = std::make_shared<Recorder>(std::vector<std::string>{"a"});
  sched.add_plugin("rec", rec, {}, {});
  sched.run();
  EXPECT_EQ(rec->seen.size(), 2u) << "the rogue's message must not be delivered";
  const auto w = sched.warnings().entries();
  ASSERT_TRUE(w.count("rogue.failed"));
  EXPECT_NE(w.at("rogue.failed").first_message.find("not one of its outputs"), std::string::npos);
}

TEST(Scheduler, SourcesLearnWhichChannelsNobodyReads) {
  // Emits on "read" and "unread" only what someone reads, as kitti_raw skips unread scans.
  class Selective final : public Source {
   public:
    void configure(SourceContext& ctx, const Params&) override { ctx_ = &ctx; }
    MeasurementPtr next() override {
      while (i_ < 10) {
        const std::string ch = i_ % 2 ? "unread" : "read";
        const Timestamp t = ++i_ * ms;
        if (ctx_->wanted(ch)) return tick(ch, t);
        ++skipped;
      }
      return nullptr;
    }
    int skipped = 0;

   private:
    SourceContext* ctx_ = nullptr;
    int i_ = 0;
  };
  FactorGraph graph;
  Scheduler sched(graph, mode(true));
  auto source = std::make_shared<Selective>();
  sched.add_source("s", source, channels_spec({"read", "unread"}), {});
  auto rec = std::make_shared<Recorder>(std::vector<std::string>{"read"});
  sched.add_plugin("rec", rec, {}, {});
  sched.run();
  EXPECT_EQ(rec->seen.size(), 5u);
  EXPECT_EQ(source->skipped, 5);
}

// Makes a keyframe with a prior per message, and checks in the next callback that the keyframe was solved and
// that the solve's event came first: what the stereo tracker relies on to track against the optimized map.
class SolveWaiter final : public Plugin {
 public:
  void configure(PluginContext& ctx, const Params&) override {
    ctx_ = &ctx;
    ctx.register_family("prior", {});
    ctx.subscribe("a", [this](const Measurement& m) {
      if (last_) {
        if (events_through_ >= last_) ++event_before_next;
        // Solved means moved from the initial x = 0 onto the prior (to the solver's tolerance).
        if (std::abs(ctx_->graph().keyframe(last_)->position.x() - last_target_) < 1e-3 * last_target_)
          ++solved_before_next;
      }
      KeyframeState s;
      s.stamp = m.stamp;
      Transaction tx = ctx_->transaction();
      last_ = tx.add_keyframe(s);
      last_target_ = static_cast<double>(m.stamp / ms);
      tx.add_factor("prior",
                    test::position_prior(last_target_),
                    {VariableRef::keyframe(last_, StateBlock::Position)});
      ctx_->submit(tx);
    });
  }
  void on_optimized(const OptimizationEvent& ev) override {
    if (!ev.global && !ev.report.free_keyframes.empty())
      events_through_ = std::max(events_through_, ev.report.free_keyframes.back());
  }
  int solved_before_next = 0, event_before_next = 0;

 private:
  PluginContext* ctx_ = nullptr;
  KeyframeId last_ = 0, events_through_ = 0;
  double last_target_ = 0;
};

TEST_P(SchedulerModes, ACreatorsNextMeasurementComesAfterItsKeyframesSolve) {
  SolverSettings settings;
  settings.window_size = 3;
  settings.anchor_first_keyframe = false;
  FactorGraph graph(settings);
  Scheduler sched(graph, mode(GetParam()));
  std::vector<MeasurementPtr> ticks;
  for (int i = 1; i <= 15; ++i) ticks.push_back(tick("a", i * 100 * ms));
  sched.add_source("s", std::make_shared<ListSource>(ticks), channels_spec({"a"}), {});
  auto waiter = std::make_shared<SolveWaiter>();
  sched.add_plugin("waiter", waiter, {}, {});
  // A second plugin whose keyframe event the solve must also wait for.
  sched.add_plugin("rec", std::make_shared<Recorder>(std::vector<std::string>{"a"}), {}, {});
  sched.run();
  EXPECT_EQ(waiter->solved_before_next, 14) << "the creator's factor, added after add_keyframe, must be in the solve";
  EXPECT_EQ(waiter->event_before_next, 14) << "the solve's event must reach the creator before its next measurement";
}

INSTANTIATE_TEST_SUITE_P(Modes, SchedulerModes, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "Deterministic" : "Threaded"; });

// Takes 2 ms per message.
class Slow final : public Plugin {
 public:
  void configure(PluginContext& ctx, const Params&) override {
    ctx.subscribe("a", [this](const Measurement&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      ++handled;
    });
  }
  std::atomic<int> handled{0};
};

TEST(SchedulerRealtime, PlaybackDropsWhatASlowPluginCannotTake) {
  FactorGraph graph;
  SchedulerSettings s = mode(false, 1.0);
  s.queue_capacity = 2;
  Scheduler sched(graph, s);
  std::vector<MeasurementPtr> a;
  for (int i = 0; i < 200; ++i) a.push_back(tick("a", i * ms / 4));  // 4 kHz for 50 ms
  sched.add_source("s", std::make_shared<ListSource>(a), channels_spec({"a"}), {});
  auto slow = std::make_shared<Slow>();
  sched.add_plugin("slow", slow, {}, {});
  const auto stats = sched.run();
  EXPECT_GT(stats.dropped, 0);
  EXPECT_EQ(slow->handled.load() + stats.dropped, 200);
  EXPECT_GT(stats.wall_s, 0.04) << "playback at rate 1 takes the data's duration";
}

TEST(SchedulerRealtime, MaxRateNeverDrops) {
  FactorGraph graph;
  SchedulerSettings s = mode(false, 0.0);
  s.queue_capacity = 2;
  Scheduler sched(graph, s);
  std::vector<MeasurementPtr> a;
  for (int i = 0; i < 50; ++i) a.push_back(tick("a", i * ms / 4));
  sched.add_source("s", std::make_shared<ListSource>(a), channels_spec({"a"}), {});
  auto slow = std::make_shared<Slow>();
  sched.add_plugin("slow", slow, {}, {});
  const auto stats = sched.run();
  EXPECT_EQ(stats.dropped, 0);
  EXPECT_EQ(slow->handled.load(), 50);
}

// Handles "a" slowly and publishes how far it got; a fast subscriber of "a" measures its lead over it.
class Progress final : public Plugin {
 public:
  explicit Progress(std::atomic<Timestamp>* slow_done, bool slow) : slow_done_(slow_done), slow_(slow) {}
  void configure(PluginContext& ctx, const Params&) override {
    ctx.subscribe("a", [this](const Measurement& m) {
      if (slow_) {
        std::this_thread::sleep_for(std::chrono::microseconds(500));
        *slow_done_ = m.stamp;
      } else {
        lead = std::max<Timestamp>(lead, m.stamp - slow_done_->load());
      }
    });
  }
  Timestamp lead = 0;  // fast: the most it ran ahead of the slow one's last handled stamp

 private:
  std::atomic<Timestamp>* slow_done_;
  bool slow_;
};

Timestamp fast_lead(double max_lag_s) {
  FactorGraph graph;
  SchedulerSettings s = mode(false, 0.0);
  s.max_lag_s = max_lag_s;
  Scheduler sched(graph, s);
  std::vector<MeasurementPtr> a;
  for (int i = 1; i <= 200; ++i) a.push_back(tick("a", i * ms));
  sched.add_source("s", std::make_shared<ListSource>(a), channels_spec({"a"}), {});
  std::atomic<Timestamp> slow_done{0};
  sched.add_plugin("slow", std::make_shared<Progress>(&slow_done, true), {}, {});
  auto fast = std::make_shared<Progress>(&slow_done, false);
  sched.add_plugin("fast", fast, {}, {});
  sched.run();
  return fast->lead;
}

TEST(SchedulerRealtime, AtMaxRateNoPluginRunsFurtherAheadThanMaxLag) {
  EXPECT_LE(fast_lead(0.010), 12 * ms) << "10 ms bound, 1 ms between measurements";
  // Without the bound the fast one runs a queue's length (64 measurements) ahead.
  EXPECT_GT(fast_lead(0), 40 * ms);
}

TEST(Scheduler, SubscribingToAnUnpublishedChannelIsAConfigError) {
  FactorGraph graph;
  Scheduler sched(graph, mode(true));
  sched.add_source("s", std::make_shared<ListSource>(std::vector<MeasurementPtr>{tick("imu", 1)}),
                   channels_spec({"imu"}), {});
  sched.add_plugin("rec", std::make_shared<Recorder>(std::vector<std::string>{"imu0"}), {}, {});
  try {
    sched.run();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "plugins.rec: subscribes to channel 'imu0', which no source publishes (published: imu)");
  }
}

}  // namespace
