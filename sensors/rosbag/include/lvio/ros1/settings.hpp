#pragma once
// The rosbag source's parameters: what `fusion_host --describe rosbag` prints, and their validated values.
#include <string>

#include "lvio/source.hpp"

namespace lvio::ros1 {

// The message types the source reads, one per published role.
inline constexpr const char* kImageType = "sensor_msgs/Image";
inline constexpr const char* kImuType = "sensor_msgs/Imu";
inline constexpr const char* kCloudType = "sensor_msgs/PointCloud2";
inline constexpr const char* kFixType = "sensor_msgs/NavSatFix";

struct Settings {
  std::string path;
  std::string left_topic, right_topic, imu_topic, lidar_topic, gnss_topic;  // empty: not read
  bool use_header_stamp = true;
  Timestamp stereo_tolerance = 3'000'000;  // ns
  Timestamp reorder_window = 500'000'000;  // ns; largest header-stamp-to-receive-time delay handled
  double gnss_default_sigma = 5.0;         // m, for fixes whose covariance is unknown

  bool stereo() const { return !left_topic.empty(); }
};

// Channels, parameters (topics, timing, calibration) with units and defaults.
PluginSpec rosbag_spec();

// Reads and cross-checks the timing and topic parameters; throws ConfigError naming the key.
Settings read_settings(const Params& params);

}  // namespace lvio::ros1
