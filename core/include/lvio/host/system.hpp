#pragma once
// Turns a composed config into a runnable system: loads each source and plugin by name, validates every
// section against its declared parameters, and applies per-family overrides after the plugins registered them.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lvio/host/config.hpp"
#include "lvio/factor_graph.hpp"
#include "lvio/host/plugin_loader.hpp"
#include "lvio/host/scheduler.hpp"

namespace lvio {

struct SystemOptions {
  std::string dataset;                // overrides the `path` parameter of the (single) source that has one
  std::optional<bool> deterministic;  // overrides scheduler.deterministic
  std::optional<double> rate;         // overrides scheduler.rate (0 = as fast as possible)
  std::vector<std::string> extra_plugin_dirs;
};

class System {
 public:
  System(ConfigNode config, const SystemOptions& options);
  ~System();

  Scheduler& scheduler() { return *scheduler_; }
  FactorGraph& graph() { return *graph_; }
  PoseGraph& pose_graph() { return *pose_graph_; }
  const ConfigNode& config() const { return config_; }
  std::string config_digest() const { return fnv1a_hex(canonical_text(config_)); }
  const PluginLoader& loader() const { return *loader_; }

  static std::vector<ParamSpec> scheduler_specs();
  static std::vector<ParamSpec> graph_specs();
  static std::vector<ParamSpec> output_specs();
  static std::vector<ParamSpec> family_specs();

 private:
  ConfigNode config_;
  std::unique_ptr<PluginLoader> loader_;
  std::unique_ptr<FactorGraph> graph_;
  std::unique_ptr<PoseGraph> pose_graph_;
  std::unique_ptr<Scheduler> scheduler_;
};

// Human-readable description of a plugin's channels and parameters, for `fusion_host --describe`.
std::string describe_plugin(const PluginLibrary& library);

}  // namespace lvio
