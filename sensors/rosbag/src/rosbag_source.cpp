// The rosbag source: reads sensor_msgs topics of a ROS1 bag (see README.md). Configuration, the bag's checks
// and the calibration happen in configure(); next() streams lazily through BagStream.
#include <algorithm>
#include <iterator>
#include <memory>

#include "lvio/source.hpp"
#include "lvio/ros1/bag_facts.hpp"
#include "lvio/ros1/bag_stream.hpp"
#include "lvio/ros1/calibration_params.hpp"
#include "lvio/ros1/settings.hpp"

namespace lvio::ros1 {
namespace {

class RosbagSource final : public Source {
 public:
  static PluginSpec spec() { return rosbag_spec(); }

  void configure(SourceContext& ctx, const Params& p) override {
    Settings s = read_settings(p);
    calibration_ = read_calibration(p, s);  // config mistakes first, before the bag is opened
    auto bag = open_bag(s.path);
    const auto topics = list_topics(*bag);
    const std::pair<const char*, const char*> checks[] = {{"stereo_left_topic", kImageType},
                                                          {"stereo_right_topic", kImageType},
                                                          {"imu_topic", kImuType},
                                                          {"lidar_topic", kCloudType},
                                                          {"gnss_topic", kFixType}};
    for (const auto& [key, type] : checks) {
      const std::string& topic = p.get_string(key);
      if (topic.empty() || check_topic(topics, topic, type, p.where(key), s.path)) continue;
      std::vector<TopicInfo> found;
      std::copy_if(topics.begin(), topics.end(), std::back_inserter(found),
                   [&](const TopicInfo& t) { return t.topic == topic; });
      ctx.diagnostics().warn("type", p.where(key) + ": " + describe_topics(found) + " in " + s.path + ", expected " +
                                         type + "; all its messages will be skipped");
    }
    const BagFacts facts = read_facts(*bag, s);
    add_bag_facts(calibration_, facts);
    frames_ = facts.frames;
    Channels ch{ctx.channel("stereo"), ctx.channel("imu"), ctx.channel("lidar"), ctx.channel("gnss")};
    stream_ = std::make_unique<BagStream>(std::move(bag), std::move(s), std::move(ch), ctx.diagnostics());
  }

  MeasurementPtr next() override { return stream_ ? stream_->next() : nullptr; }
  std::optional<std::size_t> frame_count() const override { return frames_; }
  Calibration calibration() const override { return calibration_; }

 private:
  std::unique_ptr<BagStream> stream_;
  Calibration calibration_;
  std::optional<std::size_t> frames_;
};

}  // namespace
}  // namespace lvio::ros1

LVIO_EXPORT_SOURCE(lvio::ros1::RosbagSource, "rosbag")
