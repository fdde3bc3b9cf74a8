#include "lvio/ros1/bag_facts.hpp"

#include <rosbag/view.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <map>

#include "lvio/ros1/decode.hpp"
#include "lvio/sensors/dataset_files.hpp"

namespace lvio::ros1 {

std::unique_ptr<rosbag::Bag> open_bag(const std::string& path) {
  sensors::require_file(path, "bag file");
  auto bag = std::make_unique<rosbag::Bag>();
  try {
    bag->open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw sensors::DatasetError(path + ": bag has no index (recording interrupted?); repair it with `rosbag reindex`");
  } catch (const rosbag::BagException& e) {
    throw sensors::DatasetError(path + ": not a readable ROS1 bag (truncated or corrupt?): " + e.what());
  }
  return bag;
}

std::vector<TopicInfo> list_topics(rosbag::Bag& bag) {
  rosbag::View all(bag);
  std::map<std::pair<std::string, std::string>, std::uint64_t> counts;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) counts[{c->topic, c->datatype}];
  // Counts come from the index, per topic and type, without reading messages.
  for (auto& [key, n] : counts) {
    const std::string topic = key.first, type = key.second;
    rosbag::View v(bag, [&](const rosbag::ConnectionInfo* c) { return c->topic == topic && c->datatype == type; });
    n = v.size();
  }
  std::vector<TopicInfo> out;
  for (const auto& [key, n] : counts) out.push_back({key.first, key.second, n});
  return out;
}

std::string describe_topics(const std::vector<TopicInfo>& topics) {
  if (topics.empty()) return "no topics";
  std::string out;
  for (const auto& t : topics) {
    if (!out.empty()) out += ", ";
    out += t.topic + " (" + t.type + ", " + std::to_string(t.messages) + " messages)";
  }
  return out;
}

bool check_topic(const std::vector<TopicInfo>& topics, const std::string& topic, const std::string& type,
                 const std::string& where, const std::string& path) {
  bool present = false, typed = false;
  for (const auto& t : topics) {
    present = present || t.topic == topic;
    typed = typed || (t.topic == topic && t.type == type);
  }
  if (!present)
    throw ConfigError(where + ": topic '" + topic + "' is not in " + path +
                      "; the bag has: " + describe_topics(topics));
  return typed;
}

namespace {

// Size of the first image on `topic` that deserializes, 0x0 when none of the first few does.
std::pair<int, int> first_image_size(rosbag::Bag& bag, const std::string& topic) {
  rosbag::View v(bag, rosbag::TopicQuery(topic));
  int tries = 0;
  std::vector<std::uint8_t> bytes;
  try {
    for (auto it = v.begin(); it != v.end() && tries < 10; ++it, ++tries) {
      try {
        sensor_msgs::Image img;
        std::string error;
        if (it->getMD5Sum() == ros::message_traits::md5sum<sensor_msgs::Image>() && decode(*it, bytes, img, error))
          return {static_cast<int>(img.width), static_cast<int>(img.height)};
      } catch (const std::exception&) {
        // A bad frame: the stream skips it with a warning; here the next one is tried.
      }
    }
  } catch (const std::exception&) {
    // The bag cannot be read past here; the stream reports it.
  }
  return {0, 0};
}

// 1 / the median interval between the receive times of the first messages of `topic`: robust to gaps and to
// stray messages. The times come from the index; no message is read.
double median_rate_hz(rosbag::Bag& bag, const std::string& topic, const std::string& type) {
  rosbag::View v(bag, [&](const rosbag::ConnectionInfo* c) { return c->topic == topic && c->datatype == type; });
  std::vector<std::uint64_t> times;  // ns: seconds as a double lose the microseconds
  for (auto it = v.begin(); it != v.end() && times.size() < 2001; ++it) times.push_back(it->getTime().toNSec());
  if (times.size() < 2) return 0;
  std::vector<std::uint64_t> dt;
  for (std::size_t i = 1; i < times.size(); ++i) dt.push_back(times[i] - times[i - 1]);
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  const std::uint64_t median = dt[dt.size() / 2];
  return median > 0 ? 1e9 / static_cast<double>(median) : 0;
}

}  // namespace

BagFacts read_facts(rosbag::Bag& bag, const Settings& s) {
  BagFacts f;
  if (s.stereo()) {
    std::tie(f.left_width, f.left_height) = first_image_size(bag, s.left_topic);
    std::tie(f.right_width, f.right_height) = first_image_size(bag, s.right_topic);
    f.frames = rosbag::View(bag, rosbag::TopicQuery(s.left_topic)).size();
  } else if (!s.lidar_topic.empty()) {
    f.frames = rosbag::View(bag, rosbag::TopicQuery(s.lidar_topic)).size();
  }
  if (s.stereo()) f.stereo_rate_hz = median_rate_hz(bag, s.left_topic, kImageType);
  if (!s.imu_topic.empty()) f.imu_rate_hz = median_rate_hz(bag, s.imu_topic, kImuType);
  if (!s.lidar_topic.empty()) f.lidar_rate_hz = median_rate_hz(bag, s.lidar_topic, kCloudType);
  return f;
}

}  // namespace lvio::ros1
