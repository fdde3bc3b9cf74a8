#pragma once
// Finds plugin .so files by name on a search path and opens them with dlopen. Every failure becomes a LoadError
// whose one-line message names the file and what was wrong with it.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "lvio/plugin.hpp"

namespace lvio {

class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An open library; objects it created must be destroyed before the last reference goes.
class PluginLibrary {
 public:
  PluginLibrary(std::string path, void* handle, const PluginEntry* entry);
  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  const std::string& path() const { return path_; }
  const PluginEntry& entry() const { return *entry_; }
  // The plugin's describe(); throws LoadError naming the library when that throws.
  PluginSpec spec() const;

 private:
  std::string path_;
  void* handle_;
  const PluginEntry* entry_;
};

class PluginLoader {
 public:
  // Directories are searched in order: `dirs`, then $LVIO_PLUGIN_PATH (colon-separated), then the folder the
  // core library was installed or built into.
  explicit PluginLoader(std::vector<std::string> dirs = {});
  // liblvio_<name>.so on the search path.
  std::string find(const std::string& name) const;
  std::shared_ptr<PluginLibrary> load(const std::string& name, PluginKind expected) const;
  std::shared_ptr<PluginLibrary> load_file(const std::string& path) const;
  const std::vector<std::string>& search_path() const { return dirs_; }

 private:
  std::vector<std::string> dirs_;
};

}  // namespace lvio
