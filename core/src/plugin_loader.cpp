#include "lvio/host/plugin_loader.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace lvio {
namespace fs = std::filesystem;

const char* plugin_kind_name(PluginKind k) {
  switch (k) {
    case PluginKind::Plugin:
      return "plugin";
    case PluginKind::Source:
      return "source";
  }
  return "unknown";
}

PluginLibrary::PluginLibrary(std::string path, void* handle, const PluginEntry* entry)
    : path_(std::move(path)), handle_(handle), entry_(entry) {}

PluginLibrary::~PluginLibrary() {
  if (handle_) dlclose(handle_);
}

namespace {
// Where liblvio_core.so itself lives: plugins are built next to it, and installed in lvio_fusion/plugins below it.
std::vector<std::string> core_dirs() {
  Dl_info info{};
  if (!dladdr(reinterpret_cast<void*>(&plugin_kind_name), &info) || !info.dli_fname) return {};
  const fs::path dir = fs::path(info.dli_fname).parent_path();
  return {dir.string(), (dir / "lvio_fusion" / "plugins").string()};
}
}  // namespace

PluginLoader::PluginLoader(std::vector<std::string> dirs) : dirs_(std::move(dirs)) {
  if (const char* env = std::getenv("LVIO_PLUGIN_PATH")) {
    std::stringstream ss(env);
    for (std::string d; std::getline(ss, d, ':');)
      if (!d.empty()) dirs_.push_back(d);
  }
  for (auto& d : core_dirs()) dirs_.push_back(d);
}

std::string PluginLoader::find(const std::string& name) const {
  const std::string file = "liblvio_" + name + ".so";
  for (const auto& d : dirs_) {
    const fs::path p = fs::path(d) / file;
    if (fs::is_regular_file(p)) return p.string();
  }
  std::string searched;
  for (const auto& d : dirs_) searched += (searched.empty() ? "" : ":") + d;
  throw LoadError(file + ": unknown plugin '" + name + "': no such file on the plugin path (" + searched +
                  "); add its folder to plugin_path or LVIO_PLUGIN_PATH");
}

std::shared_ptr<PluginLibrary> PluginLoader::load_file(const std::string& path) const {
  if (!fs::is_regular_file(path)) throw LoadError(path + ": plugin library not found");
  dlerror();
  // RTLD_NODELETE: cost functions and manifolds a plugin made live on in the graph after the plugin is gone, and
  // their code must stay mapped until then.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (!handle) {
    const char* err = dlerror();
    throw LoadError(path + ": cannot load plugin library: " + (err ? err : "unknown dlopen error"));
  }
  using EntryFn = const PluginEntry* (*)();
  dlerror();
  void* symbol = dlsym(handle, LVIO_ENTRY_SYMBOL);
  if (!symbol) {
    dlclose(handle);
    throw LoadError(path + ": not a Lvio-Fusion plugin: missing entry point " LVIO_ENTRY_SYMBOL
                           " (export it with LVIO_EXPORT_PLUGIN or LVIO_EXPORT_SOURCE)");
  }
  const PluginEntry* entry = reinterpret_cast<EntryFn>(symbol)();
  if (!entry) {
    dlclose(handle);
    throw LoadError(path + ": entry point " LVIO_ENTRY_SYMBOL " returned null");
  }
  if (entry->abi_version != kAbiVersion) {
    const auto found = entry->abi_version;
    dlclose(handle);
    throw LoadError(path + ": plugin ABI version " + std::to_string(found) + ", this core expects " +
                    std::to_string(kAbiVersion) + "; rebuild the plugin against this core");
  }
  const bool factory_ok = entry->describe && entry->name &&
                          ((entry->kind == PluginKind::Plugin && entry->create_plugin) ||
                           (entry->kind == PluginKind::Source && entry->create_source));
  if (!factory_ok) {
    dlclose(handle);
    throw LoadError(path + ": entry point is incomplete (missing name, describe or factory)");
  }
  return std::make_shared<PluginLibrary>(path, handle, entry);
}

PluginSpec PluginLibrary::spec() const {
  try {
    return entry_->describe();
  } catch (const std::exception& e) {
    throw LoadError(path_ + ": describe() failed: " + e.what());
  } catch (...) {
    throw LoadError(path_ + ": describe() failed with an exception that is not a std::exception");
  }
}

std::shared_ptr<PluginLibrary> PluginLoader::load(const std::string& name, PluginKind expected) const {
  auto lib = load_file(find(name));
  if (name != lib->entry().name)
    throw LoadError(lib->path() + ": file is named for '" + name + "' but the plugin calls itself '" +
                    lib->entry().name + "'");
  if (lib->entry().kind != expected)
    throw LoadError(lib->path() + ": '" + name + "' is a " + plugin_kind_name(lib->entry().kind) + ", not a " +
                    plugin_kind_name(expected));
  return lib;
}

}  // namespace lvio
