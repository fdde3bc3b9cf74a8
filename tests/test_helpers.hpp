#pragma once
// Small in-process sources and plugins for driving the scheduler without dlopen.
#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <deque>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "lvio/host/config.hpp"
#include "lvio/plugin.hpp"

namespace lvio::test {

// A keyframe position held at (x, 0, 0): the factor the scheduler tests attach, on a Position block.
struct PositionPrior {
  double x;
  template <class T>
  bool operator()(const T* p, T* r) const {
    r[0] = p[0] - T(x);
    r[1] = p[1];
    r[2] = p[2];
    return true;
  }
};
inline std::shared_ptr<ceres::CostFunction> position_prior(double x) {
  return std::make_shared<ceres::AutoDiffCostFunction<PositionPrior, 3, 3>>(new PositionPrior{x});
}

inline MeasurementPtr tick(const std::string& channel, Timestamp stamp, int value = 0) {
  return std::make_shared<Measurement>(Measurement{stamp, channel, CustomData{"test.tick", value}});
}

// Emits the measurements it is given, in the given order (which may be wrong on purpose).
class ListSource final : public Source {
 public:
  explicit ListSource(std::vector<MeasurementPtr> items) : items_(items.begin(), items.end()) {}
  void configure(SourceContext&, const Params&) override {}
  MeasurementPtr next() override {
    if (items_.empty()) return nullptr;
    auto m = items_.front();
    items_.pop_front();
    return m;
  }

 private:
  std::deque<MeasurementPtr> items_;
};

inline PluginSpec channels_spec(const std::vector<std::string>& roles) {
  PluginSpec s;
  for (const auto& r : roles) s.channels.push_back({r, "custom", ""});
  return s;
}

// Records every (channel, stamp) it receives, in arrival order.
class Recorder final : public Plugin {
 public:
  explicit Recorder(std::vector<std::string> channels) : channels_(std::move(channels)) {}
  void configure(PluginContext& ctx, const Params&) override {
    for (const auto& c : channels_)
      ctx.subscribe(c, [this](const Measurement& m) {
        std::lock_guard lock(mutex);
        seen.emplace_back(m.channel, m.stamp);
      });
  }
  std::mutex mutex;
  std::vector<std::pair<std::string, Timestamp>> seen;

 private:
  std::vector<std::string> channels_;
};

}  // namespace lvio::test
