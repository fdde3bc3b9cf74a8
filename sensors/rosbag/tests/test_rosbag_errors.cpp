// Bags that cannot be read, topics that are not there or not what they claim: errors from configure() name the
// file and the key; a bad topic type is skipped with warnings.
#include <gtest/gtest.h>

#include <fstream>

#include "drive_bag.hpp"
#include "lvio/host/plugin_loader.hpp"
#include "lvio/ros1/bag_facts.hpp"
#include "lvio/ros1/bag_stream.hpp"
#include "lvio/ros1/settings.hpp"
#include "lvio/sensors/dataset_files.hpp"
#include "lvio_test/source_harness.hpp"

namespace lvio::ros1::test {
namespace {

// The source as configure() builds it, without the .so: settings, bag checks, stream.
class DirectSource final : public Source {
 public:
  void configure(SourceContext& ctx, const Params& p) override {
    const Settings s = read_settings(p);
    auto bag = open_bag(s.path);
    const auto topics = list_topics(*bag);
    for (const char* key : {"imu_topic", "lidar_topic", "gnss_topic"})
      if (!p.get_string(key).empty()) check_topic(topics, p.get_string(key), "", p.where(key), s.path);
    stream_ = std::make_unique<BagStream>(std::move(bag), s, Channels{}, ctx.diagnostics());
  }
  MeasurementPtr next() override { return stream_->next(); }

 private:
  std::unique_ptr<BagStream> stream_;
};

template <class Error>
std::string error_of(const std::string& yaml) {
  lvio::test::SourceHarness h;
  DirectSource s;
  try {
    h.configure(s, rosbag_spec(), yaml);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

class BadBags : public ::testing::Test {
 protected:
  void SetUp() override { write_drive_bag(dir.file("drive.bag")); }
  TempDir dir;
};

TEST_F(BadBags, MissingFile) {
  const std::string path = dir.file("nope.bag");
  const auto msg = error_of<sensors::DatasetError>("path: " + path + "\nimu_topic: /imu0\n");
  EXPECT_EQ(msg, path + ": bag file not found");
}

TEST_F(BadBags, NotABag) {
  const std::string path = dir.file("notes.bag");
  std::ofstream(path) << "this is a text file, not a bag\n";
  const auto msg = error_of<sensors::DatasetError>("path: " + path + "\nimu_topic: /imu0\n");
  EXPECT_EQ(msg.rfind(path + ": not a readable ROS1 bag", 0), 0u) << msg;
  std::ofstream(dir.file("empty.bag"));
  EXPECT_EQ(error_of<sensors::DatasetError>("path: " + dir.file("empty.bag") + "\nimu_topic: /imu0\n")
                .rfind(dir.file("empty.bag") + ": not a readable ROS1 bag", 0),
            0u);
}

TEST_F(BadBags, TruncatedBagsAreRefusedAtConfigure) {
  const std::string whole = dir.file("drive.bag"), cut = dir.file("cut.bag");
  const auto size = std::filesystem::file_size(whole);
  for (const double keep : {0.001, 0.3, 0.8, 0.9999}) {
    std::filesystem::copy_file(whole, cut, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(cut, static_cast<std::uintmax_t>(static_cast<double>(size) * keep));
    const auto msg = error_of<sensors::DatasetError>("path: " + cut + "\nimu_topic: /imu0\n");
    EXPECT_EQ(msg.find(cut + ": "), 0u) << keep << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST_F(BadBags, CorruptBytesInTheIndexAreRefusedAtConfigure) {
  const std::string path = dir.file("drive.bag");
  const auto size = std::filesystem::file_size(path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size - 2000));  // the index and connection records are at the end
    for (int i = 0; i < 1500; ++i) f.put(static_cast<char>(0xA5 ^ i));
  }
  const auto msg = error_of<sensors::DatasetError>("path: " + path + "\nimu_topic: /imu0\n");
  EXPECT_EQ(msg.find(path + ": "), 0u) << msg;
}

TEST_F(BadBags, AMissingTopicListsWhatTheBagHas) {
  const std::string path = dir.file("drive.bag");
  const auto msg = error_of<ConfigError>("path: " + path + "\nimu_topic: /imu0\nlidar_topic: /velodyne_points\n");
  EXPECT_EQ(msg.find("test.yaml:3: sources.source.lidar_topic: topic '/velodyne_points' is not in " + path +
                     "; the bag has: /cam0/image_raw (sensor_msgs/Image, 20 messages), "
                     "/cam1/image_raw (sensor_msgs/Image, 19 messages), /gps/fix (sensor_msgs/NavSatFix, 11 messages), "
                     "/imu0 (sensor_msgs/Imu, 403 messages), /imu0 (std_msgs/String, 1 messages), "
                     "/points_raw (sensor_msgs/PointCloud2, 20 messages)"),
            0u)
      << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

TEST_F(BadBags, ATopicOfAnotherTypeIsSkippedWithWarnings) {
  // The real plugin warns at configure that the GPS topic holds no Imu, then skips each message.
  auto library = PluginLoader({LVIO_PLUGIN_DIR}).load("rosbag", PluginKind::Source);
  std::unique_ptr<Source> source(library->entry().create_source());
  lvio::test::SourceHarness h;
  h.configure(*source, library->spec(), "path: " + dir.file("drive.bag") + "\nimu_topic: /gps/fix\n");
  const auto out = lvio::test::SourceHarness::drain(*source);
  EXPECT_TRUE(out.empty());
  const auto entries = h.warnings().entries();
  ASSERT_EQ(entries.count("source.type"), 1u);
  EXPECT_EQ(entries.at("source.type").count, 1 + 11);  // the configure warning, then each of the 11 messages
  EXPECT_NE(entries.at("source.type")
                .first_message.find(
                    "test.yaml:2: sources.source.imu_topic: /gps/fix (sensor_msgs/NavSatFix, 11 messages) in " +
                    dir.file("drive.bag") + ", expected sensor_msgs/Imu; all its messages will be skipped"),
            std::string::npos)
      << entries.at("source.type").first_message;
}

TEST_F(BadBags, ConfigMistakesComeBeforeTheBagIsOpened) {
  auto library = PluginLoader({LVIO_PLUGIN_DIR}).load("rosbag", PluginKind::Source);
  std::unique_ptr<Source> source(library->entry().create_source());
  lvio::test::SourceHarness h;
  try {
    h.configure(*source, library->spec(), "path: /does/not/exist.bag\nstereo_left_topic: /l\nstereo_right_topic: /r\n");
    FAIL() << "configure accepted stereo without calibration";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("required with stereo topics"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lvio::ros1::test
