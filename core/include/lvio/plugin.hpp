#pragma once
// The plugin API: what a processing plugin implements and what the core offers it. The entry point and the data
// source API are in lvio/source.hpp, which compiles without the factor graph and Ceres; kAbiVersion there covers
// this file too.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lvio/factor_graph.hpp"
#include "lvio/pose_graph.hpp"
#include "lvio/source.hpp"
#include "lvio/transaction.hpp"

namespace lvio {

struct KeyframeEvent {
  KeyframeId id = 0;
  Timestamp stamp = 0;
  std::string created_by;
};

// After a solve: its report, with the immutable snapshot of the states and factor costs it left. Plugins read
// their states and residuals from `report.snapshot`, not from the graph, which may already have moved on.
struct OptimizationEvent {
  bool global = false;
  SolveReport report;
};

// How a global solve treats the local window. Hold: the window's estimate stands and the past bends onto it (GPS,
// whose fixes the window already fuses). Follow: the window is free in the solve and then moves rigidly with its
// newest keyframe's solution, its landmarks and maps with it (a loop closing on the current place corrects the
// window's drift too). A rigid move leaves the residual of every factor between window states as it was, and so
// between them and the world directions that turn with it (WorldFrame::Direction: the IMU's gravity). Follow
// applies only once keyframes have left the window; until then it waits for a later solve.
enum class WindowMotion { Hold, Follow };

// The body pose T_world_body at a stamp, as one plugin (the IMU, once initialized) can predict it for others.
using PosePredictor = std::function<std::optional<Eigen::Isometry3d>(Timestamp)>;

// What the core offers a plugin. Valid from configure() until the plugin is destroyed.
class PluginContext {
 public:
  using Callback = std::function<void(const Measurement&)>;
  virtual ~PluginContext() = default;

  virtual const std::string& instance_name() const = 0;
  // The channel the config assigns to one of the plugin's declared roles.
  virtual std::string channel(const std::string& role) const = 0;
  // Callbacks run on the plugin's own core-owned thread (inline in deterministic mode), in timestamp order. A
  // plugin that reports frame poses takes its frames from its first subscription: when that channel falls silent
  // (a camera outage), the core fills the frames with the pose predictor's.
  virtual void subscribe(const std::string& channel, Callback callback) = 0;
  // A named helper thread owned and joined by the core: `step` does one unit of work and returns whether more is
  // pending; the returned function wakes it. In deterministic mode steps run inline between measurements.
  virtual std::function<void()> spawn_worker(const std::string& name, std::function<bool()> step) = 0;

  // The local window, read-only: a plugin changes it only by submitting transactions.
  virtual const FactorGraph& graph() const = 0;
  // From configure(): a factor family of this plugin; the config's overrides of it apply on top.
  virtual void register_family(const std::string& name, const FamilyOptions& defaults) = 0;
  // A transaction whose ids are reserved from the graph (lvio/transaction.hpp).
  virtual Transaction transaction() = 0;
  // Applies `tx` whole, or nothing of it (std::invalid_argument naming what is wrong). A keyframe in it is
  // announced to every other plugin, and its local solve runs once each has answered: when its on_keyframe
  // returns, or, if it called defer_answer() there, when it submits a transaction that answers the keyframe. The
  // creator's next measurement comes after the optimization event of that solve, in every run mode, so a tracker
  // always tracks against its keyframe's solved map.
  virtual void submit(const Transaction& tx) = 0;
  // From on_keyframe(ev): this plugin's factors for ev.id come later (the lidar waits for the sweep centred on the
  // keyframe), in a transaction that answers it, possibly an empty one. The solve waits at most
  // scheduler.solve_wait for it: of data time in deterministic runs, of wall time in threaded ones.
  virtual void defer_answer(KeyframeId id) = 0;
  // The keyframe pose graph, read-only, for global factors (GPS positions, loops) on any keyframe: its nodes are
  // the keyframes, and request_global_optimization() solves it and moves the keyframes with the solution.
  // Requests that come while one is pending are merged; Follow wins over Hold.
  virtual const PoseGraph& pose_graph() const = 0;
  // From configure(): a factor family of the pose graph; registering a name twice keeps the first options.
  virtual void register_pose_graph_family(const std::string& name, const FamilyOptions& defaults) = 0;
  // A plugin changes the pose graph only with its transactions (variables, values, fixed flags, factors and
  // removals; no keyframes): applied whole, or nothing of it (std::invalid_argument naming what is wrong).
  virtual Transaction pose_graph_transaction() = 0;
  virtual void submit_to_pose_graph(const Transaction& tx) = 0;
  // One output pose per processed frame; stored relative to the newest keyframe so it follows later corrections.
  virtual void report_frame_pose(Timestamp stamp, const Eigen::Isometry3d& T_world_body) = 0;
  virtual void request_global_optimization(WindowMotion window = WindowMotion::Hold) = 0;
  // Motion prediction shared between plugins without them knowing each other: the latest provider wins, nullptr
  // withdraws. The predictor runs on the asking plugin's thread, so it must guard its own state.
  virtual void provide_pose_prediction(PosePredictor predictor) = 0;
  virtual std::optional<Eigen::Isometry3d> predict_pose(Timestamp stamp) const = 0;
  // Sends a measurement to the subscribers of m->channel, which must be one of this plugin's output roles'
  // channels. Delivery is queued like any measurement, after the current callback returns.
  virtual void publish(MeasurementPtr m) = 0;
  virtual Diagnostics& diagnostics() = 0;
  // The calibration the sources reported for a channel; throws std::out_of_range naming the channel if none did.
  virtual const ChannelCalibration& calibration(const std::string& channel) const = 0;
  virtual const std::string& body_frame() const = 0;
};

// A processing plugin. configure() subscribes and registers factor families; throwing there aborts the run with
// the plugin's file named. Exceptions from callbacks mark the plugin Failed and the run goes on without it.
class Plugin {
 public:
  virtual ~Plugin() = default;
  virtual void configure(PluginContext& ctx, const Params& params) = 0;
  virtual void on_keyframe(const KeyframeEvent&) {}
  virtual void on_optimized(const OptimizationEvent&) {}
  virtual void on_finish() {}
};

}  // namespace lvio

// Exports the entry point of a plugin: `Class` has `static lvio::PluginSpec spec();`.
#define LVIO_EXPORT_PLUGIN(Class, NameLiteral)                                                     \
  extern "C" __attribute__((visibility("default"))) const lvio::PluginEntry* lvio_plugin_entry() { \
    static const lvio::PluginEntry entry{lvio::kAbiVersion,                                        \
                                         NameLiteral,                                              \
                                         lvio::PluginKind::Plugin,                                 \
                                         &Class::spec,                                             \
                                         []() -> lvio::Plugin* { return new Class(); },            \
                                         nullptr};                                                 \
    return &entry;                                                                                 \
  }
