#pragma once
// The composed configuration: YAML files with `include:`, plus `--set` overrides, as one tree in which every
// node remembers the file and line it came from, so any later validation error can point at it.
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "lvio/params.hpp"

namespace lvio {

struct ConfigNode {
  enum class Kind { Null, Scalar, Sequence, Map };
  Kind kind = Kind::Null;
  std::string scalar;
  std::vector<std::pair<std::string, ConfigNode>> entries;  // a map, in file order
  std::vector<ConfigNode> items;                            // a sequence
  std::string file;
  int line = 0;

  const ConfigNode* find(const std::string& key) const;
  ConfigNode* find(const std::string& key);
  ConfigNode& get_or_add(const std::string& key);
  std::string where() const;  // "file:line"
  bool is_map() const { return kind == Kind::Map; }
};

// Loads a file and its includes (relative to the including file; the including file wins on conflicts).
ConfigNode load_config_file(const std::string& path);
// Parses YAML text; `origin` names it in errors.
ConfigNode parse_config_text(const std::string& text, const std::string& origin);
// Applies "dotted.key=value"; the value is parsed as YAML, so lists ("[1, 2]") work.
void apply_override(ConfigNode& root, const std::string& assignment);
// Deep merge: maps merge key by key, anything else in `over` replaces what is in `base`.
void merge_config(ConfigNode& base, const ConfigNode& over);

// Checks `node` (a map, or null for "all defaults") against `specs`. `path` is the dotted prefix used in
// messages; keys in `reserved` belong to the caller and are skipped.
Params resolve_params(const ConfigNode* node, const std::vector<ParamSpec>& specs, const std::string& path,
                      const std::set<std::string>& reserved = {});
// Throws ConfigError naming the first key of `node` not in `allowed`.
void reject_unknown_keys(const ConfigNode& node, const std::set<std::string>& allowed, const std::string& path);
// Scalar helpers with the same one-line error style.
std::string require_scalar(const ConfigNode& node, const std::string& path);
std::vector<std::string> scalar_list(const ConfigNode& node, const std::string& path);

// Canonical text of the tree (sorted nothing, file order kept), used for the run's config digest.
std::string canonical_text(const ConfigNode& node);
std::string fnv1a_hex(const std::string& text);

}  // namespace lvio
