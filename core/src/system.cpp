#include "lvio/host/system.hpp"

#include "lvio/param_table.hpp"

#include <filesystem>
#include <sstream>

namespace lvio {
namespace fs = std::filesystem;

namespace {

const std::set<std::string> kTopLevel = {"plugin_path", "scheduler", "graph", "output", "sources", "plugins"};

std::map<std::string, std::string> channel_map(const ConfigNode* node, const std::string& path) {
  std::map<std::string, std::string> out;
  if (!node || node->kind == ConfigNode::Kind::Null) return out;
  if (!node->is_map())
    throw ConfigError(node->where() + ": " + path + ": expected a map of role: channel, e.g. {imu: oxts_imu}");
  for (const auto& [role, ch] : node->entries) out[role] = require_scalar(ch, path + "." + role);
  return out;
}

std::string library_name(const ConfigNode& section, const std::string& key, const std::string& instance,
                         const std::string& path) {
  const ConfigNode* n = section.find(key);
  return n ? require_scalar(*n, path + "." + key) : instance;
}

RobustLoss parse_loss(const std::string& s) {
  if (s == "huber") return RobustLoss::Huber;
  if (s == "cauchy") return RobustLoss::Cauchy;
  return RobustLoss::None;
}

// Wraps an object made by a library so the library stays open until the object is gone.
template <class T>
std::shared_ptr<T> keep_library(T* object, std::shared_ptr<PluginLibrary> lib) {
  return std::shared_ptr<T>(object, [lib](T* p) { delete p; });
}

// The library's factory called for config section `path`; a factory that throws or returns nothing is the
// library's fault, and the message says which library.
template <class T>
std::shared_ptr<T> create(const std::shared_ptr<PluginLibrary>& lib, T* (*factory)(), const std::string& path) {
  T* object = nullptr;
  try {
    object = factory();
  } catch (const std::exception& e) {
    throw LoadError(lib->path() + ": " + path + ": creating the " + plugin_kind_name(lib->entry().kind) +
                    " failed: " + e.what());
  }
  if (!object) throw LoadError(lib->path() + ": " + path + ": its factory returned no " + plugin_kind_name(lib->entry().kind));
  return keep_library(object, lib);
}

template <class Fn>
void configuring(const PluginLibrary& lib, const std::string& path, Fn&& fn) {
  try {
    fn();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw LoadError(lib.path() + ": " + path + ": configure failed: " + e.what());
  }
}

}  // namespace

namespace {

// The scheduler's and the window's settings, bound by name to their parameters; the defaults are the structs'.
const ParamTable<SchedulerSettings>& output_table() {
  using S = SchedulerSettings;
  static const ParamTable<S> table =
      ParamTable<S>()
          .text("trajectory_from", &S::trajectory_from, "plugin whose frames are output (empty: the first to report)")
          .real("max_predicted", &S::max_predicted_s, "s",
                "longest stretch without that plugin's input that the pose predictor (the IMU) fills with flagged "
                "frames (0: none)",
                0);
  return table;
}

const ParamTable<SchedulerSettings>& scheduler_table() {
  using S = SchedulerSettings;
  static const ParamTable<S> table =
      ParamTable<S>()
          .boolean("deterministic", &S::deterministic, "single-threaded, bit-identical runs (what the tests use)")
          .real("rate", &S::rate, "x", "real-time playback rate, 3 = three times faster than recorded; 0 = max", 0)
          .real("silence_timeout", &S::silence_timeout_s, "s",
                "a channel quiet this long (or 5 periods) is reported silent", 0.001)
          .integer("queue_capacity", &S::queue_capacity, "messages", "pending measurements per plugin in real-time mode",
                   1, 100000)
          .real("late_threshold", &S::late_threshold_s, "s", "delay after playback time that counts a measurement as late",
                0)
          .real("max_lag", &S::max_lag_s, "s",
                "as fast as possible (rate 0): a measurement waits until every plugin has handled those older by this "
                "much (0: no bound)",
                0)
          .real("solve_wait", &S::solve_wait_s, "s",
                "longest wait for a keyframe's solve: of its creator, and of the solve for an answer a plugin owes it "
                "(data time in deterministic runs)",
                0);
  return table;
}

const ParamTable<SolverSettings>& graph_table() {
  using G = SolverSettings;
  static const ParamTable<G> table =
      ParamTable<G>()
          .integer("window_size", &G::window_size, "keyframes", "keyframes free in the local optimization", 1, 1000)
          .integer("max_iterations", &G::max_iterations, "", "Levenberg-Marquardt iterations per solve", 1, 1000)
          .real("function_tolerance", &G::function_tolerance, "",
                "stop a solve when an iteration lowers the cost by less than this fraction", 1e-12, 0.1)
          .integer("num_threads", &G::num_threads, "", "Ceres threads per solve (1 in deterministic mode)", 1, 64)
          .boolean("anchor_first_keyframe", &G::anchor_first_keyframe, "hold the first keyframe's pose fixed (gauge)")
          .choice("old_keyframes", &G::old_keyframes,
                  "keyframes leaving the window: held fixed with their factors, or marginalized into a prior",
                  std::vector<std::pair<std::string, OldKeyframes>>{{"fix", OldKeyframes::Fix},
                                                                    {"marginalize", OldKeyframes::Marginalize}});
  return table;
}

}  // namespace

std::vector<ParamSpec> System::scheduler_specs() { return scheduler_table().specs(); }
std::vector<ParamSpec> System::output_specs() { return output_table().specs(); }
std::vector<ParamSpec> System::graph_specs() { return graph_table().specs(); }

std::vector<ParamSpec> System::family_specs() {
  return {
      ParamSpec::real("weight", 1.0, "", "multiplies the family's robustified cost", 0),
      ParamSpec::text("loss", "none", "robust kernel", {"none", "huber", "cauchy"}),
      ParamSpec::real("loss_scale", 1.0, "residual units", "robust kernel threshold", 1e-9),
      ParamSpec::boolean("local", true, "part of the sliding-window optimization"),
      ParamSpec::boolean("marginalize", true,
                         "old_keyframes: marginalize folds this family's factors on leaving keyframes into the prior"),
  };
}

System::System(ConfigNode config, const SystemOptions& options) : config_(std::move(config)) {
  reject_unknown_keys(config_, kTopLevel, "");
  const std::string base_dir = fs::path(config_.file).parent_path().string();

  std::vector<std::string> dirs = options.extra_plugin_dirs;
  if (const ConfigNode* pp = config_.find("plugin_path"))
    for (const auto& d : scalar_list(*pp, "plugin_path"))
      dirs.push_back(fs::path(d).is_absolute() || base_dir.empty() ? d : (fs::path(base_dir) / d).string());
  loader_ = std::make_unique<PluginLoader>(dirs);

  const Params sched = resolve_params(config_.find("scheduler"), scheduler_specs(), "scheduler");
  const Params graph = resolve_params(config_.find("graph"), graph_specs(), "graph", {"families"});
  const ConfigNode* output = config_.find("output");
  const Params out = resolve_params(output, output_specs(), "output");

  SchedulerSettings ss = scheduler_table().fill(sched);
  if (options.deterministic) ss.deterministic = *options.deterministic;
  if (options.rate) ss.rate = *options.rate;
  ss = output_table().fill(out, ss);

  SolverSettings gs = graph_table().fill(graph);
  if (ss.deterministic) gs.num_threads = 1;

  graph_ = std::make_unique<FactorGraph>(gs);
  pose_graph_ = std::make_unique<PoseGraph>();
  scheduler_ = std::make_unique<Scheduler>(*graph_, ss, pose_graph_.get());

  // Sources.
  const ConfigNode* sources = config_.find("sources");
  if (!sources || !sources->is_map() || sources->entries.empty())
    throw ConfigError(config_.where() + ": sources: expected a map with at least one data source");
  bool dataset_used = options.dataset.empty();
  for (const auto& entry : sources->entries) {
    const std::string& instance = entry.first;  // a named reference: lambdas below capture it
    const ConfigNode& section = entry.second;
    const std::string path = "sources." + instance;
    if (!section.is_map() && section.kind != ConfigNode::Kind::Null)
      throw ConfigError(section.where() + ": " + path + ": expected a map");
    const std::string name = library_name(section, "source", instance, path);
    auto lib = loader_->load(name, PluginKind::Source);
    const PluginSpec spec = lib->spec();
    ConfigNode node = section;
    const bool has_path =
        std::any_of(spec.params.begin(), spec.params.end(), [](const ParamSpec& p) { return p.name == "path"; });
    if (!options.dataset.empty() && has_path) {
      if (dataset_used)
        throw ConfigError("--dataset: more than one source takes a path; set each with --set sources.NAME.path=DIR");
      ConfigNode& p = node.get_or_add("path");
      p = ConfigNode{ConfigNode::Kind::Scalar, options.dataset, {}, {}, "--dataset", 0};
      dataset_used = true;
    }
    const Params params = resolve_params(&node, spec.params, path, {"source", "channels"});
    const auto channels = channel_map(section.find("channels"), path + ".channels");
    auto source = create(lib, lib->entry().create_source, path);
    configuring(*lib, path, [&] { scheduler_->add_source(instance, source, spec, params, channels); });
  }
  if (!dataset_used) throw ConfigError("--dataset: no source in this config takes a dataset path");

  // Plugins, in config order: that is also their dispatch order.
  if (const ConfigNode* plugins = config_.find("plugins")) {
    if (!plugins->is_map() && plugins->kind != ConfigNode::Kind::Null)
      throw ConfigError(plugins->where() + ": plugins: expected a map of instance: settings");
    for (const auto& entry : plugins->entries) {
      const std::string& instance = entry.first;
      const ConfigNode& section = entry.second;
      const std::string path = "plugins." + instance;
      if (!section.is_map() && section.kind != ConfigNode::Kind::Null)
        throw ConfigError(section.where() + ": " + path + ": expected a map");
      const std::string name = library_name(section, "plugin", instance, path);
      auto lib = loader_->load(name, PluginKind::Plugin);
      const PluginSpec spec = lib->spec();
      const Params params = resolve_params(&section, spec.params, path, {"plugin", "channels"});
      const auto channels = channel_map(section.find("channels"), path + ".channels");
      auto plugin = create(lib, lib->entry().create_plugin, path);
      configuring(*lib, path, [&] { scheduler_->add_plugin(instance, plugin, spec, params, channels); });
    }
  }

  // Family overrides apply over what the plugins registered, field by field, in the window's graph and in the
  // pose graph alike (a plugin registers a global family under the same name).
  if (const ConfigNode* gnode = config_.find("graph")) {
    if (const ConfigNode* families = gnode->find("families")) {
      if (!families->is_map()) throw ConfigError(families->where() + ": graph.families: expected a map");
      for (const auto& entry : families->entries) {
        const std::string& family = entry.first;
        const ConfigNode& node = entry.second;
        const std::string path = "graph.families." + family;
        const bool local = graph_->has_family(family), global = pose_graph_->has_family(family);
        if (!local && !global) {
          std::string known;
          for (const auto& f : graph_->family_names()) known += (known.empty() ? "" : ", ") + f;
          throw ConfigError(node.where() + ": " + path +
                            ": no plugin registers this family (registered: " + (known.empty() ? "none" : known) + ")");
        }
        const Params p = resolve_params(&node, family_specs(), path);
        auto given = [&](const char* k) { return node.is_map() && node.find(k); };
        auto override = [&](FamilyOptions o) {
          if (given("weight")) o.weight = p.get_double("weight");
          if (given("loss")) o.loss = parse_loss(p.get_string("loss"));
          if (given("loss_scale")) o.loss_scale = p.get_double("loss_scale");
          if (given("local")) o.in_local = p.get_bool("local");
          if (given("marginalize")) o.marginalize = p.get_bool("marginalize");
          return o;
        };
        if (local) graph_->set_family_options(family, override(graph_->family_options(family)));
        if (global) pose_graph_->set_family_options(family, override(pose_graph_->family_options(family)));
      }
    }
  }
}

System::~System() {
  scheduler_.reset();  // plugins die before the graph they reference
  graph_.reset();
}

std::string describe_plugin(const PluginLibrary& library) {
  const PluginSpec spec = library.spec();
  std::ostringstream out;
  out << library.entry().name << " (" << plugin_kind_name(library.entry().kind) << ", " << library.path() << ")\n";
  if (!spec.description.empty()) out << "  " << spec.description << "\n";
  const bool source = library.entry().kind == PluginKind::Source;
  out << "\nchannels (" << (source ? "published" : "subscribed") << "):\n";
  if (spec.channels.empty()) out << "  none\n";
  for (const auto& c : spec.channels)
    out << "  " << c.role << " [" << c.payload << "]" << (c.output && !source ? " (output)" : "") << "  "
        << c.description << "\n";
  out << "\nparameters:\n";
  if (spec.params.empty()) out << "  none\n";
  for (const auto& p : spec.params) {
    out << "  " << p.name << " (" << param_type_name(p.type) << ")";
    if (p.required) {
      out << " required";
    } else {
      out << " default " << (p.default_value.empty() ? "\"\"" : p.default_value);
    }
    if (!p.unit.empty()) out << " " << p.unit;
    if (p.min || p.max)
      out << ", range [" << (p.min ? format_number(*p.min) : "-inf") << ", " << (p.max ? format_number(*p.max) : "inf")
          << "]";
    if (!p.choices.empty()) {
      out << ", one of:";
      for (const auto& c : p.choices) out << " " << c;
    }
    out << "\n      " << p.description << "\n";
  }
  return out.str();
}

}  // namespace lvio
