#pragma once
// The data-source API, and what every .so shares: the spec a plugin or source describes itself with, the
// extern "C" entry point and the ABI version. A source includes this alone: it compiles without the factor graph
// and without Ceres (tests/test_source_api.cpp checks). Bump kAbiVersion whenever anything in this file,
// lvio/plugin.hpp or their includes changes layout.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lvio/calibration.hpp"
#include "lvio/diagnostics.hpp"
#include "lvio/measurement.hpp"
#include "lvio/params.hpp"

namespace lvio {

// 5: request_global_optimization(WindowMotion).
inline constexpr std::uint32_t kAbiVersion = 7;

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

class Plugin;  // lvio/plugin.hpp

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

// Exports the entry point of a source: `Class` has `static lvio::PluginSpec spec();`.
#define LVIO_EXPORT_SOURCE(Class, NameLiteral)                                                       \
  extern "C" __attribute__((visibility("default"))) const lvio::PluginEntry* lvio_plugin_entry() {   \
    static const lvio::PluginEntry entry{lvio::kAbiVersion, NameLiteral, lvio::PluginKind::Source,   \
                                         &Class::spec,      nullptr,     []() -> lvio::Source* { return new Class(); }}; \
    return &entry;                                                                                   \
  }
