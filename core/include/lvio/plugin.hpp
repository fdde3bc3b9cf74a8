#pragma once
// The plugin API: what a plugin or a data source implements, what the core offers it, and the one extern "C"
// entry point every .so exports. Bump kAbiVersion whenever anything in this file or its includes changes layout.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lvio/calibration.hpp"
#include "lvio/diagnostics.hpp"
#include "lvio/factor_graph.hpp"
#include "lvio/measurement.hpp"
#include "lvio/params.hpp"
#include "lvio/pose_graph.hpp"
#include "lvio/transaction.hpp"

namespace lvio {

inline constexpr std::uint32_t kAbiVersion = 4;

enum class PluginKind : std::uint32_t { Plugin = 1, Source = 2 };
const char* plugin_kind_name(PluginKind k);

// A channel role the plugin reads (or the source writes). YAML maps roles to channel names; by default the
// channel is named like the role.
struct ChannelSpec {
  std::string role;
  std::string payload;  // payload_kind() of what travels on it
  std::string description;
  bool output = false;  // the plugin publishes on it (PluginContext::publish) instead of reading it
};

struct PluginSpec {
  std::string description;
  std::vector<ParamSpec> params;
  std::vector<ChannelSpec> channels;
};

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
  // Callbacks run on the plugin's own core-owned thread (inline in deterministic mode), in timestamp order.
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
  // The keyframe pose graph, for global factors (GPS positions, loops) on any keyframe: its nodes are the
  // keyframes, and request_global_optimization() solves it and moves the window with the solution.
  virtual PoseGraph& pose_graph() = 0;
  // One output pose per processed frame; stored relative to the newest keyframe so it follows later corrections.
  virtual void report_frame_pose(Timestamp stamp, const Eigen::Isometry3d& T_world_body) = 0;
  virtual void request_global_optimization() = 0;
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

// What the core offers a data source.
class SourceContext {
 public:
  virtual ~SourceContext() = default;
  virtual const std::string& instance_name() const = 0;
  virtual std::string channel(const std::string& role) const = 0;
  virtual Diagnostics& diagnostics() = 0;
  // False when no plugin reads the channel, so a source can skip decoding it (scans nobody registers). Valid from
  // the first next(); true outside a scheduler.
  virtual bool wanted(const std::string& /*channel*/) const { return true; }
};

struct StampedPose {
  Timestamp stamp = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// A data source: yields measurements in non-decreasing stamp order, nullptr at the end. A bad frame is skipped
// with a diagnostics warning; an unreadable dataset throws from configure().
class Source {
 public:
  virtual ~Source() = default;
  virtual void configure(SourceContext& ctx, const Params& params) = 0;
  virtual MeasurementPtr next() = 0;
  // Frames the run will produce, for the progress bar; empty when unknown.
  virtual std::optional<std::size_t> frame_count() const { return std::nullopt; }
  // Ground truth in the frame fusion_host writes its trajectory in; empty when the dataset has none.
  virtual std::vector<StampedPose> ground_truth() const { return {}; }
  // Calibration keyed by channel role (the scheduler renames roles to channels). Valid after configure().
  virtual Calibration calibration() const { return {}; }
};

// The record behind the entry point. abi_version comes first so a mismatch is detected before anything else
// is read.
struct PluginEntry {
  std::uint32_t abi_version;
  const char* name;
  PluginKind kind;
  PluginSpec (*describe)();
  Plugin* (*create_plugin)();
  Source* (*create_source)();
};

}  // namespace lvio

#define LVIO_ENTRY_SYMBOL "lvio_plugin_entry"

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

#define LVIO_EXPORT_SOURCE(Class, NameLiteral)                                                       \
  extern "C" __attribute__((visibility("default"))) const lvio::PluginEntry* lvio_plugin_entry() {   \
    static const lvio::PluginEntry entry{lvio::kAbiVersion, NameLiteral, lvio::PluginKind::Source,   \
                                         &Class::spec,      nullptr,     []() -> lvio::Source* { return new Class(); }}; \
    return &entry;                                                                                   \
  }
