// The plugin library exports the source under its name, with the declared channels and parameters.
#include <gtest/gtest.h>

#include "lvio/host/plugin_loader.hpp"

namespace {

TEST(KittiRawPlugin, LoadsAsASourceNamedKittiRaw) {
  const lvio::PluginLoader loader;
  const auto lib = loader.load_file(LVIO_KITTI_PLUGIN);
  EXPECT_EQ(std::string(lib->entry().name), "kitti_raw");
  EXPECT_EQ(lib->entry().kind, lvio::PluginKind::Source);
  const lvio::PluginSpec spec = lib->spec();
  std::vector<std::string> roles, params;
  for (const auto& c : spec.channels) roles.push_back(c.role);
  for (const auto& p : spec.params) params.push_back(p.name);
  EXPECT_EQ(roles, (std::vector<std::string>{"stereo", "velodyne", "imu", "gps"}));
  EXPECT_EQ(params, (std::vector<std::string>{"path", "calib_dir", "layout", "start_frame", "max_frames", "gps_from"}));
  std::unique_ptr<lvio::Source> source(lib->entry().create_source());
  EXPECT_NE(source, nullptr);
}

}  // namespace
