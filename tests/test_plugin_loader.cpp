#include <gtest/gtest.h>

#include <cstdlib>

#include "lvio/host/plugin_loader.hpp"
#include "lvio/host/system.hpp"

namespace {
using lvio::LoadError;
using lvio::PluginKind;

std::string load_error(const lvio::PluginLoader& loader, const std::string& name,
                       PluginKind kind = PluginKind::Plugin) {
  try {
    loader.load(name, kind);
  } catch (const LoadError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "errors are one line: " << msg;
    return msg;
  }
  return "(no error)";
}

const std::string kDir = LVIO_TEST_PLUGIN_DIR;

TEST(PluginLoader, LoadsARealPluginAndItsSpec) {
  const lvio::PluginLoader loader({LVIO_PLUGIN_DIR});
  const auto lib = loader.load("odometry", PluginKind::Plugin);
  EXPECT_EQ(std::string(lib->entry().name), "odometry");
  EXPECT_EQ(lib->entry().abi_version, lvio::kAbiVersion);
  EXPECT_FALSE(lib->spec().params.empty());
  EXPECT_NE(lvio::describe_plugin(*lib).find("keyframe_distance (number) default 2 m"), std::string::npos);
}

TEST(PluginLoader, MissingLibraryFile) {
  const lvio::PluginLoader loader;
  try {
    loader.load_file("/nonexistent/liblvio_ghost.so");
    FAIL();
  } catch (const LoadError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/liblvio_ghost.so: plugin library not found");
  }
}

TEST(PluginLoader, UnknownPluginNameListsTheSearchPath) {
  const lvio::PluginLoader loader({kDir});
  const auto msg = load_error(loader, "stereo_typo");
  EXPECT_NE(msg.find("liblvio_stereo_typo.so: unknown plugin 'stereo_typo'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(kDir), std::string::npos) << msg;
}

TEST(PluginLoader, MissingEntryPoint) {
  const auto msg = load_error(lvio::PluginLoader({kDir}), "no_entry");
  EXPECT_NE(msg.find(kDir + "/liblvio_no_entry.so: not a Lvio-Fusion plugin: missing entry point"), std::string::npos)
      << msg;
}

TEST(PluginLoader, AbiMismatch) {
  const auto msg = load_error(lvio::PluginLoader({kDir}), "wrong_abi");
  EXPECT_NE(msg.find("liblvio_wrong_abi.so: plugin ABI version " + std::to_string(lvio::kAbiVersion + 1) +
                     ", this core expects " + std::to_string(lvio::kAbiVersion)),
            std::string::npos)
      << msg;
}

TEST(PluginLoader, CorruptLibrary) {
  const auto msg = load_error(lvio::PluginLoader({kDir}), "corrupt");
  EXPECT_NE(msg.find("liblvio_corrupt.so: cannot load plugin library"), std::string::npos) << msg;
}

TEST(PluginLoader, NameMismatch) {
  const auto msg = load_error(lvio::PluginLoader({kDir}), "misnamed");
  EXPECT_NE(msg.find("liblvio_misnamed.so: file is named for 'misnamed' but the plugin calls itself 'someone_else'"),
            std::string::npos)
      << msg;
}

TEST(PluginLoader, KindMismatch) {
  const auto msg = load_error(lvio::PluginLoader({LVIO_PLUGIN_DIR}), "synthetic", PluginKind::Plugin);
  EXPECT_NE(msg.find("'synthetic' is a source, not a plugin"), std::string::npos) << msg;
}

TEST(PluginLoader, EnvironmentPathIsSearched) {
  ::setenv("LVIO_PLUGIN_PATH", ("/nonexistent:" + kDir).c_str(), 1);
  const lvio::PluginLoader loader;
  ::unsetenv("LVIO_PLUGIN_PATH");
  EXPECT_EQ(loader.find("throws_on_configure"), kDir + "/liblvio_throws_on_configure.so");
}

}  // namespace
