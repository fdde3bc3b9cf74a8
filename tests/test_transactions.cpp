// Transactions on the factor graph, and the solve trigger that waits for every plugin's answer to a keyframe.
#include <gtest/gtest.h>

#include <ceres/autodiff_cost_function.h>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>

#include "lvio/host/scheduler.hpp"
#include "solve_trigger.hpp"
#include "test_helpers.hpp"

namespace {
using namespace lvio;
using test::channels_spec;
using test::ListSource;
using test::tick;
constexpr Timestamp ms = 1'000'000;

std::shared_ptr<ceres::CostFunction> prior(double x) { return test::position_prior(x); }
std::string what(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Transaction, AFactorMayNameTheKeyframeAndVariableOfItsOwnTransaction) {
  FactorGraph g;
  g.register_family("prior", {});
  Transaction tx = g.transaction();
  const KeyframeId k = tx.add_keyframe({});
  const VariableId v = tx.add_variable("point", {1, 2, 3});
  tx.add_factor("prior", prior(5), {VariableRef::keyframe(k, StateBlock::Position)});
  tx.add_factor("prior", prior(7), {VariableRef::variable(v)});
  EXPECT_EQ(g.keyframe_count(), 0u) << "nothing reaches the graph before apply";
  g.apply(tx);
  EXPECT_EQ(g.keyframe_count(), 1u);
  EXPECT_EQ(g.factor_count("prior"), 2u);
  ASSERT_TRUE(g.variable_value(v));
  EXPECT_EQ((*g.variable_value(v))[0], 1.0);
}

TEST(Transaction, AppliesWholeOrNotAtAll) {
  FactorGraph g;
  g.register_family("prior", {});
  const KeyframeId kept = g.add_keyframe({});
  // Valid items first, one bad factor last: none of it may be applied.
  Transaction tx = g.transaction();
  const KeyframeId k = tx.add_keyframe({});
  const VariableId v = tx.add_variable("point", {0, 0, 0});
  tx.add_factor("prior", prior(1), {VariableRef::keyframe(k, StateBlock::Position)});
  tx.set_variable_value(v, {4, 4, 4});
  tx.remove_keyframe(kept);
  tx.add_factor("no_such_family", prior(1), {VariableRef::variable(v)});
  EXPECT_NE(what([&] { g.apply(tx); }).find("'no_such_family' was never registered"), std::string::npos);
  EXPECT_EQ(g.keyframe_count(), 1u);
  EXPECT_TRUE(g.keyframe(kept));
  EXPECT_FALSE(g.variable_value(v));
  EXPECT_EQ(g.factor_count(), 0u);

  // A factor on a block the same transaction removes, or one that never existed, is refused too.
  Transaction removes = g.transaction();
  removes.remove_keyframe(kept);
  removes.add_factor("prior", prior(1), {VariableRef::keyframe(kept, StateBlock::Position)});
  EXPECT_NE(what([&] { g.apply(removes); }).find("removed or unknown block (keyframe"), std::string::npos);
  EXPECT_TRUE(g.keyframe(kept));
  Transaction wrong_size = g.transaction();
  const VariableId small = wrong_size.add_variable("scalar", {0});
  wrong_size.add_factor("prior", prior(1), {VariableRef::variable(small)});
  EXPECT_NE(what([&] { g.apply(wrong_size); }).find("has size 1, cost expects 3"), std::string::npos);
  EXPECT_FALSE(g.variable_value(small));
}

TEST(SolveTrigger, AKeyframeIsReadyOnceEveryOwedAnswerIsInAndKeyframesBecomeReadyInOrder) {
  int fired = 0;
  SolveTrigger t([&] { ++fired; });
  t.open(1, 100 * ms, {"imu", "lidar"});
  t.defer(1, "lidar");
  t.handled(1, "imu");
  t.handled(1, "lidar");  // its event returned, but it deferred: still owed
  EXPECT_EQ(t.ready_through(), 0u);
  t.open(2, 200 * ms, {"imu"});
  t.handled(2, "imu");
  EXPECT_EQ(t.ready_through(), 0u) << "keyframe 2 is complete, but keyframe 1 still waits";
  t.answered(1, "lidar");
  EXPECT_EQ(t.ready_through(), 2u);
  EXPECT_EQ(fired, 1);
  t.open(3, 300 * ms, {});
  EXPECT_EQ(t.ready_through(), 3u) << "nothing owed: ready at once";
}

TEST(SolveTrigger, OwedAnswersExpireInDataTimeAndAFailedPluginOwesNothing) {
  SolveTrigger t([] {});
  t.open(1, 100 * ms, {"lidar", "gps"});
  t.defer(1, "lidar");
  t.handled(1, "gps");
  EXPECT_TRUE(t.expire_data(1000 * ms, 1.0).empty()) << "0.9 s after the keyframe: not yet";
  const auto expired = t.expire_data(1101 * ms, 1.0);
  ASSERT_EQ(expired.size(), 1u);
  EXPECT_EQ(expired[0], "lidar");
  EXPECT_EQ(t.ready_through(), 1u);
  t.open(2, 1200 * ms, {"lidar"});
  t.defer(2, "lidar");
  t.release("lidar");
  EXPECT_EQ(t.ready_through(), 2u);
}

// Makes a keyframe on every message of channel "a" with a prior in the same transaction.
class Creator final : public Plugin {
 public:
  void configure(PluginContext& ctx, const Params&) override {
    ctx_ = &ctx;
    ctx.register_family("creator", {});
    ctx.subscribe("a", [this](const Measurement& m) {
      Transaction tx = ctx_->transaction();
      const KeyframeId id = tx.add_keyframe(KeyframeState{0, m.stamp});
      tx.add_factor("creator", prior(static_cast<double>(m.stamp / ms)), {VariableRef::keyframe(id, StateBlock::Position)});
      ctx_->submit(tx);
      ctx_->report_frame_pose(m.stamp, Eigen::Isometry3d::Identity());
    });
  }

 private:
  PluginContext* ctx_ = nullptr;
};

// Answers each keyframe with the measurement its own channel "b" brings 5 ms after it, as the lidar does with the
// sweep centred on a keyframe: deferred when the event comes first, at once when it comes after (threaded, the
// dispatcher may hand "b" over before the creator has made the keyframe). Checks that each keyframe's first solve
// holds both plugins' factors.
class LateAnswer final : public Plugin {
 public:
  explicit LateAnswer(bool answers = true) : answers_(answers) {}
  void configure(PluginContext& ctx, const Params&) override {
    ctx_ = &ctx;
    ctx.register_family("late", {});
    ctx.subscribe("b", [this](const Measurement& m) {
      if (!answers_) return;
      if (waiting_.empty()) {
        early_.push_back(m.stamp);
        return;
      }
      answer(waiting_.front().first, m.stamp);
      waiting_.erase(waiting_.begin());
    });
  }
  void on_keyframe(const KeyframeEvent& ev) override {
    for (auto b = early_.begin(); b != early_.end(); ++b)
      if (*b >= ev.stamp) {
        answer(ev.id, *b);
        early_.erase(early_.begin(), b + 1);
        return;
      }
    waiting_.emplace_back(ev.id, ev.stamp);
    ctx_->defer_answer(ev.id);
  }
  void on_optimized(const OptimizationEvent& ev) override {
    if (ev.global || !ev.report.snapshot) return;
    std::lock_guard lock(m_);
    for (KeyframeId k : ev.report.free_keyframes) {
      if (!first_solve_seen_.insert(k).second) continue;
      auto f = factor_of_.find(k);
      if (f != factor_of_.end() && ev.report.snapshot->cost(f->second)) ++first_solves_with_factor;
    }
  }
  std::atomic<int> first_solves_with_factor{0};

 private:
  void answer(KeyframeId k, Timestamp stamp) {
    Transaction tx = ctx_->transaction();
    tx.answer(k);
    const FactorId f =
        tx.add_factor("late", prior(static_cast<double>(stamp / ms)), {VariableRef::keyframe(k, StateBlock::Position)});
    ctx_->submit(tx);
    std::lock_guard lock(m_);
    factor_of_[k] = f;
  }
  bool answers_;
  PluginContext* ctx_ = nullptr;
  std::vector<std::pair<KeyframeId, Timestamp>> waiting_;
  std::vector<Timestamp> early_;  // measurements of "b" that came before their keyframe
  std::mutex m_;
  std::map<KeyframeId, FactorId> factor_of_;
  std::set<KeyframeId> first_solve_seen_;
};

// Builds a transaction with a keyframe and factors, then throws before submitting it.
class ThrowsMidTransaction final : public Plugin {
 public:
  void configure(PluginContext& ctx, const Params&) override {
    ctx_ = &ctx;
    ctx.register_family("half", {});
    ctx.subscribe("a", [this](const Measurement&) {
      Transaction tx = ctx_->transaction();
      const KeyframeId id = tx.add_keyframe({});
      tx.add_factor("half", prior(1), {VariableRef::keyframe(id, StateBlock::Position)});
      throw std::runtime_error("gave up half-way");
    });
  }

 private:
  PluginContext* ctx_ = nullptr;
};

class Executors : public ::testing::TestWithParam<bool> {
 protected:
  SchedulerSettings settings(double solve_wait_s = 1.0) const {
    SchedulerSettings s;
    s.deterministic = GetParam();
    s.solve_wait_s = solve_wait_s;
    return s;
  }
  static std::vector<MeasurementPtr> stream(int n) {
    std::vector<MeasurementPtr> items;
    for (int i = 1; i <= n; ++i) {
      items.push_back(tick("a", i * 100 * ms));
      items.push_back(tick("b", i * 100 * ms + 5 * ms));
    }
    return items;
  }
};

TEST_P(Executors, TheSolveOfAKeyframeHoldsEveryPluginsFactorsForIt) {
  SolverSettings solver;
  solver.anchor_first_keyframe = false;
  FactorGraph graph(solver);
  Scheduler sched(graph, settings());
  sched.add_source("s", std::make_shared<ListSource>(stream(12)), channels_spec({"a", "b"}), {});
  sched.add_plugin("creator", std::make_shared<Creator>(), {}, {});
  auto late = std::make_shared<LateAnswer>();
  sched.add_plugin("late", late, {}, {});
  const RunStats stats = sched.run();
  EXPECT_EQ(stats.keyframes, 12u);
  EXPECT_EQ(late->first_solves_with_factor.load(), 12)
      << "each keyframe's first solve must wait for the factor its second plugin sends 5 ms later";
  EXPECT_EQ(graph.factor_count("late"), 10u);  // the window's: the two oldest were retired
}

TEST_P(Executors, AnAnswerThatNeverComesExpiresAndTheRunGoesOn) {
  SolverSettings solver;
  solver.anchor_first_keyframe = false;
  FactorGraph graph(solver);
  Scheduler sched(graph, settings(0.25));
  sched.add_source("s", std::make_shared<ListSource>(stream(8)), channels_spec({"a", "b"}), {});
  sched.add_plugin("creator", std::make_shared<Creator>(), {}, {});
  sched.add_plugin("late", std::make_shared<LateAnswer>(false), {}, {});
  const RunStats stats = sched.run();
  EXPECT_EQ(stats.frames, 8u);
  EXPECT_GE(stats.local_solves, 1u);
  EXPECT_EQ(sched.warnings().entries().count("late.answer_timeout"), 1u) << "a true warning names the plugin";
}

TEST_P(Executors, AHalfBuiltTransactionOfAFailingPluginLeavesNothingBehind) {
  FactorGraph graph;
  Scheduler sched(graph, settings());
  sched.add_source("s", std::make_shared<ListSource>(stream(3)), channels_spec({"a", "b"}), {});
  sched.add_plugin("half", std::make_shared<ThrowsMidTransaction>(), {}, {});
  const RunStats stats = sched.run();
  EXPECT_EQ(graph.keyframe_count(), 0u);
  EXPECT_EQ(graph.factor_count(), 0u);
  EXPECT_EQ(stats.keyframes, 0u);
}

INSTANTIATE_TEST_SUITE_P(Modes, Executors, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "Inline" : "Threaded"; });

}  // namespace
