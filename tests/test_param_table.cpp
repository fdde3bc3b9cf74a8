// Options structs filled by name from their declared parameters, with the defaults written once, in the struct.
#include <gtest/gtest.h>

#include "lvio/host/config.hpp"
#include "lvio/host/scheduler.hpp"
#include "lvio/host/system.hpp"
#include "lvio/param_table.hpp"

namespace {
using namespace lvio;

struct Inner {
  int window = 21;
  double back_check = 0.5;
};
enum class Mode { Fast, Careful };
struct Options {
  Inner inner;
  double sigma = 1.5;
  bool flag = true;
  std::size_t capacity = 64;
  std::string name = "left";
  Mode mode = Mode::Careful;
};

ParamTable<Options> table() {
  return ParamTable<Options>()
      .real("sigma", &Options::sigma, "px", "noise", 0.1, 10)
      .integer<int>("window", [](Options& o) -> int& { return o.inner.window; }, "px", "KLT window", 3, 99)
      .real("back_check", [](Options& o) -> double& { return o.inner.back_check; }, "px", "round trip")
      .boolean("flag", &Options::flag, "a switch")
      .integer("capacity", &Options::capacity, "messages", "queue")
      .text("name", &Options::name, "which", {"left", "right"})
      .choice("mode", &Options::mode, "how", std::vector<std::pair<std::string, Mode>>{{"fast", Mode::Fast}, {"careful", Mode::Careful}});
}

const ParamSpec& spec(const std::vector<ParamSpec>& specs, const std::string& name) {
  for (const ParamSpec& s : specs)
    if (s.name == name) return s;
  throw std::out_of_range(name);
}

TEST(ParamTable, DefaultsAreTheStructsAndUnitsComeWithTheirParameter) {
  const auto specs = table().specs();
  EXPECT_EQ(spec(specs, "sigma").default_value, "1.5");
  EXPECT_EQ(spec(specs, "sigma").unit, "px");
  EXPECT_EQ(spec(specs, "window").default_value, "21");
  EXPECT_EQ(spec(specs, "back_check").default_value, "0.5");
  EXPECT_EQ(spec(specs, "flag").default_value, "true");
  EXPECT_EQ(spec(specs, "capacity").default_value, "64");
  EXPECT_EQ(spec(specs, "name").default_value, "left");
  EXPECT_EQ(spec(specs, "mode").default_value, "careful");
}

TEST(ParamTable, FillsEachFieldByItsNameWhateverTheOrder) {
  const ConfigNode node = parse_config_text("{window: 31, mode: fast, sigma: 2.5, capacity: 8}", "test.yaml");
  const Options o = table().fill(resolve_params(&node, table().specs(), "plugins.x"));
  EXPECT_EQ(o.inner.window, 31);
  EXPECT_EQ(o.sigma, 2.5);
  EXPECT_EQ(o.capacity, 8u);
  EXPECT_EQ(o.mode, Mode::Fast);
  EXPECT_EQ(o.inner.back_check, 0.5) << "unset parameters keep the struct's default";
  EXPECT_TRUE(o.flag);
  EXPECT_EQ(o.name, "left");
}

TEST(ParamTable, AnEnumDefaultThatIsNoneOfItsValuesIsRefused) {
  struct Bad {
    Mode mode = static_cast<Mode>(7);
  };
  EXPECT_THROW(ParamTable<Bad>().choice("mode", &Bad::mode, "how",
                                        std::vector<std::pair<std::string, Mode>>{{"fast", Mode::Fast}}),
               std::logic_error);
}

// The core's own tables: an empty config gives the structs' defaults back, field for field.
TEST(ParamTable, TheSchedulerOutputAndGraphSpecsAreTheirStructsDefaults) {
  const Params sched = resolve_params(nullptr, System::scheduler_specs(), "scheduler");
  const SchedulerSettings s;
  EXPECT_EQ(sched.get_bool("deterministic"), s.deterministic);
  EXPECT_EQ(sched.get_double("rate"), s.rate);
  EXPECT_EQ(sched.get_double("silence_timeout"), s.silence_timeout_s);
  EXPECT_EQ(static_cast<std::size_t>(sched.get_int("queue_capacity")), s.queue_capacity);
  EXPECT_EQ(sched.get_double("late_threshold"), s.late_threshold_s);
  EXPECT_EQ(sched.get_double("max_lag"), s.max_lag_s);
  EXPECT_EQ(sched.get_double("solve_wait"), s.solve_wait_s);
  const Params out = resolve_params(nullptr, System::output_specs(), "output");
  EXPECT_EQ(out.get_string("trajectory_from"), s.trajectory_from);
  EXPECT_EQ(out.get_double("max_predicted"), s.max_predicted_s);
  const Params graph = resolve_params(nullptr, System::graph_specs(), "graph");
  const SolverSettings g;
  EXPECT_EQ(graph.get_int("window_size"), g.window_size);
  EXPECT_EQ(graph.get_int("max_iterations"), g.max_iterations);
  EXPECT_EQ(graph.get_double("function_tolerance"), g.function_tolerance);
  EXPECT_EQ(graph.get_int("num_threads"), g.num_threads);
  EXPECT_EQ(graph.get_bool("anchor_first_keyframe"), g.anchor_first_keyframe);
  EXPECT_EQ(graph.get_string("old_keyframes"), "fix");
  EXPECT_EQ(g.old_keyframes, OldKeyframes::Fix);
}

}  // namespace
