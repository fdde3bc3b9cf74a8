#include "lvio/host/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <sstream>

namespace lvio {
namespace fs = std::filesystem;

const ConfigNode* ConfigNode::find(const std::string& key) const {
  for (const auto& [k, v] : entries)
    if (k == key) return &v;
  return nullptr;
}

ConfigNode* ConfigNode::find(const std::string& key) {
  for (auto& [k, v] : entries)
    if (k == key) return &v;
  return nullptr;
}

ConfigNode& ConfigNode::get_or_add(const std::string& key) {
  if (ConfigNode* n = find(key)) return *n;
  if (kind == Kind::Null) kind = Kind::Map;
  ConfigNode child;
  child.file = file;
  child.line = line;
  entries.emplace_back(key, std::move(child));
  return entries.back().second;
}

std::string ConfigNode::where() const {
  if (line <= 0) return file.empty() ? "<config>" : file;
  return file + ":" + std::to_string(line);
}

namespace {

ConfigNode convert(const YAML::Node& y, const std::string& file) {
  ConfigNode n;
  n.file = file;
  n.line = y.Mark().line >= 0 ? y.Mark().line + 1 : 0;
  switch (y.Type()) {
    case YAML::NodeType::Scalar:
      n.kind = ConfigNode::Kind::Scalar;
      n.scalar = y.Scalar();
      break;
    case YAML::NodeType::Sequence:
      n.kind = ConfigNode::Kind::Sequence;
      for (const auto& item : y) n.items.push_back(convert(item, file));
      break;
    case YAML::NodeType::Map:
      n.kind = ConfigNode::Kind::Map;
      for (const auto& kv : y) {
        const std::string key = kv.first.as<std::string>();
        if (n.find(key)) {
          throw ConfigError(file + ":" + std::to_string(kv.first.Mark().line + 1) + ": " + key + ": duplicate key");
        }
        n.entries.emplace_back(key, convert(kv.second, file));
      }
      break;
    default:
      n.kind = ConfigNode::Kind::Null;
  }
  return n;
}

ConfigNode parse_yaml(const std::string& text, const std::string& origin) {
  try {
    return convert(YAML::Load(text), origin);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(origin + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": malformed YAML: " + e.msg);
  }
}

ConfigNode load_recursive(const fs::path& path, std::vector<fs::path>& stack) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(path, ec);
  if (std::find(stack.begin(), stack.end(), canonical) != stack.end())
    throw ConfigError(path.string() + ": include cycle (" + stack.back().string() + " includes it again)");
  if (!fs::is_regular_file(path)) throw ConfigError(path.string() + ": config file not found");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw ConfigError(path.string() + ": cannot read config file");
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);

  ConfigNode node = parse_yaml(text, path.string());
  if (node.kind == ConfigNode::Kind::Null) {
    node.kind = ConfigNode::Kind::Map;
    node.line = 1;
  }
  if (!node.is_map()) throw ConfigError(node.where() + ": the top level of a config must be a map of keys");
  const ConfigNode* include = node.find("include");
  if (!include) return node;

  stack.push_back(canonical);
  ConfigNode merged;
  merged.kind = ConfigNode::Kind::Map;
  merged.file = node.file;
  merged.line = node.line;
  for (const std::string& rel : scalar_list(*include, "include")) {
    const fs::path child = fs::path(rel).is_absolute() ? fs::path(rel) : path.parent_path() / rel;
    try {
      merge_config(merged, load_recursive(child, stack));
    } catch (const ConfigError& e) {
      if (std::string(e.what()).rfind(child.string(), 0) == 0 && !fs::is_regular_file(child))
        throw ConfigError(include->where() + ": include: file not found: " + child.string());
      throw;
    }
  }
  stack.pop_back();
  node.entries.erase(
      std::remove_if(node.entries.begin(), node.entries.end(), [](const auto& kv) { return kv.first == "include"; }),
      node.entries.end());
  merge_config(merged, node);
  return merged;
}

std::string describe_value(const ConfigNode& n) {
  switch (n.kind) {
    case ConfigNode::Kind::Scalar:
      return "\"" + n.scalar + "\"";
    case ConfigNode::Kind::Sequence:
      return "a list";
    case ConfigNode::Kind::Map:
      return "a map";
    default:
      return "nothing";
  }
}

bool parse_int(const std::string& s, std::int64_t& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno || *end != '\0') return false;
  out = v;
  return true;
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v)) return false;
  out = v;
  return true;
}

std::string expectation(const ParamSpec& spec) {
  std::string e = std::string(param_type_name(spec.type));
  if (spec.min || spec.max) {
    std::ostringstream r;
    r << " in [" << (spec.min ? format_number(*spec.min) : "-inf") << ", "
      << (spec.max ? format_number(*spec.max) : "inf") << "]";
    e += r.str();
  }
  if (!spec.choices.empty()) {
    e += " (one of";
    for (const auto& c : spec.choices) e += " " + c;
    e += ")";
  }
  if (!spec.unit.empty()) e += " in " + spec.unit;
  return e;
}

ParamValue convert_value(const ConfigNode& n, const ParamSpec& spec, const std::string& key) {
  auto fail = [&]() -> ConfigError {
    return ConfigError(n.where() + ": " + key + ": expected " + expectation(spec) + ", got " + describe_value(n));
  };
  auto in_range = [&](double v) { return (!spec.min || v >= *spec.min) && (!spec.max || v <= *spec.max); };
  auto number = [&](const ConfigNode& item) {
    double v = 0;
    if (item.kind != ConfigNode::Kind::Scalar || !parse_double(item.scalar, v) || !in_range(v)) throw fail();
    return v;
  };
  switch (spec.type) {
    case ParamType::Bool:
      if (n.kind == ConfigNode::Kind::Scalar && (n.scalar == "true" || n.scalar == "false")) return n.scalar == "true";
      throw fail();
    case ParamType::Int: {
      std::int64_t v = 0;
      if (n.kind != ConfigNode::Kind::Scalar || !parse_int(n.scalar, v) || !in_range(static_cast<double>(v)))
        throw fail();
      return v;
    }
    case ParamType::Double:
      return number(n);
    case ParamType::String:
      if (n.kind != ConfigNode::Kind::Scalar) throw fail();
      if (!spec.choices.empty() && std::find(spec.choices.begin(), spec.choices.end(), n.scalar) == spec.choices.end())
        throw fail();
      return n.scalar;
    case ParamType::DoubleList: {
      if (n.kind != ConfigNode::Kind::Sequence) throw fail();
      std::vector<double> v;
      for (const auto& item : n.items) v.push_back(number(item));
      return v;
    }
    case ParamType::StringList: {
      if (n.kind != ConfigNode::Kind::Sequence) throw fail();
      std::vector<std::string> v;
      for (const auto& item : n.items) {
        if (item.kind != ConfigNode::Kind::Scalar) throw fail();
        v.push_back(item.scalar);
      }
      return v;
    }
  }
  throw fail();
}

void canonical(const ConfigNode& n, std::string& out) {
  switch (n.kind) {
    case ConfigNode::Kind::Scalar:
      out += "'" + n.scalar + "'";
      break;
    case ConfigNode::Kind::Sequence:
      out += "[";
      for (const auto& i : n.items) {
        canonical(i, out);
        out += ",";
      }
      out += "]";
      break;
    case ConfigNode::Kind::Map:
      out += "{";
      for (const auto& [k, v] : n.entries) {
        out += k + ":";
        canonical(v, out);
        out += ",";
      }
      out += "}";
      break;
    default:
      out += "~";
  }
}

}  // namespace

ConfigNode load_config_file(const std::string& path) {
  std::vector<fs::path> stack;
  return load_recursive(path, stack);
}

ConfigNode parse_config_text(const std::string& text, const std::string& origin) { return parse_yaml(text, origin); }

void merge_config(ConfigNode& base, const ConfigNode& over) {
  if (base.is_map() && over.is_map()) {
    for (const auto& [k, v] : over.entries) {
      if (ConfigNode* existing = base.find(k)) {
        merge_config(*existing, v);
      } else {
        base.entries.emplace_back(k, v);
      }
    }
    return;
  }
  base = over;
}

void apply_override(ConfigNode& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + assignment + ": expected KEY=VALUE, e.g. plugins.stereo.max_features=800");
  const std::string key = assignment.substr(0, eq);
  const std::string origin = "--set";
  ConfigNode value = parse_yaml(assignment.substr(eq + 1), origin + " " + key);
  std::function<void(ConfigNode&)> stamp = [&](ConfigNode& n) {
    n.file = origin;
    n.line = 0;
    for (auto& [k, v] : n.entries) stamp(v);
    for (auto& i : n.items) stamp(i);
  };
  stamp(value);
  ConfigNode* node = &root;
  std::string part;
  std::stringstream ss(key);
  std::vector<std::string> parts;
  while (std::getline(ss, part, '.')) {
    if (part.empty()) throw ConfigError(origin + ": empty key component");
    parts.push_back(part);
  }
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (node->kind != ConfigNode::Kind::Map && node->kind != ConfigNode::Kind::Null)
      throw ConfigError(origin + ": " + parts[i - 1] + " is not a map (at " + node->where() + ")");
    node = &node->get_or_add(parts[i]);
  }
  merge_config(*node, value);
}

void reject_unknown_keys(const ConfigNode& node, const std::set<std::string>& allowed, const std::string& path) {
  if (node.kind == ConfigNode::Kind::Null) return;
  if (!node.is_map()) throw ConfigError(node.where() + ": " + path + ": expected a map, got " + describe_value(node));
  for (const auto& [k, v] : node.entries) {
    if (allowed.count(k)) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw ConfigError(v.where() + ": " + (path.empty() ? k : path + "." + k) +
                      ": unknown key; expected one of: " + list);
  }
}

std::string require_scalar(const ConfigNode& node, const std::string& path) {
  if (node.kind != ConfigNode::Kind::Scalar)
    throw ConfigError(node.where() + ": " + path + ": expected a single value, got " + describe_value(node));
  return node.scalar;
}

std::vector<std::string> scalar_list(const ConfigNode& node, const std::string& path) {
  if (node.kind == ConfigNode::Kind::Scalar) return {node.scalar};
  if (node.kind != ConfigNode::Kind::Sequence)
    throw ConfigError(node.where() + ": " + path + ": expected a value or a list, got " + describe_value(node));
  std::vector<std::string> out;
  for (const auto& item : node.items) out.push_back(require_scalar(item, path));
  return out;
}

Params resolve_params(const ConfigNode* node, const std::vector<ParamSpec>& specs, const std::string& path,
                      const std::set<std::string>& reserved) {
  std::set<std::string> allowed = reserved;
  for (const auto& s : specs) allowed.insert(s.name);
  if (node) reject_unknown_keys(*node, allowed, path);
  Params params;
  for (const auto& spec : specs) {
    const std::string key = path.empty() ? spec.name : path + "." + spec.name;
    const ConfigNode* given = node && node->is_map() ? node->find(spec.name) : nullptr;
    if (given && given->kind != ConfigNode::Kind::Null) {
      params.set(spec.name, convert_value(*given, spec, key), given->where() + ": " + key);
      continue;
    }
    if (spec.required || (spec.default_value.empty() && spec.type != ParamType::String)) {
      const std::string at = node ? node->where() : path;
      throw ConfigError(at + ": " + key + ": missing required parameter (" + expectation(spec) + ")");
    }
    const ConfigNode def = spec.type == ParamType::String
                               ? ConfigNode{ConfigNode::Kind::Scalar, spec.default_value, {}, {}, "default", 0}
                               : parse_yaml(spec.default_value, "default of " + key);
    params.set(spec.name, convert_value(def, spec, key), "default: " + key);
  }
  return params;
}

std::string canonical_text(const ConfigNode& node) {
  std::string out;
  canonical(node, out);
  return out;
}

std::string fnv1a_hex(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace lvio
