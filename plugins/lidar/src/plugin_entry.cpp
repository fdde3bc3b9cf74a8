// The shared object's entry point; the plugin itself is in the static library the tests link too.
#include "lidar_plugin.hpp"

LVIO_EXPORT_PLUGIN(lvio::lidar::LidarPlugin, "lidar")
