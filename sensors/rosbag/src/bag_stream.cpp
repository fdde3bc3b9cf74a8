#include "lvio/ros1/bag_stream.hpp"

#include <algorithm>
#include <boost/make_shared.hpp>

#include "lvio/ros1/conversions.hpp"
#include "lvio/ros1/decode.hpp"
#include "lvio/sensors/dataset_files.hpp"

namespace lvio::ros1 {

BagStream::BagStream(std::unique_ptr<rosbag::Bag> bag, Settings settings, Channels channels, Diagnostics& diagnostics,
                     std::size_t max_buffered_bytes)
    : bag_(std::move(bag)),
      settings_(std::move(settings)),
      channels_(std::move(channels)),
      diag_(diagnostics),
      pairer_(settings_.stereo_tolerance),
      order_(max_buffered_bytes) {
  const std::pair<const std::string*, Role> topics[] = {{&settings_.left_topic, Role::Left},
                                                        {&settings_.right_topic, Role::Right},
                                                        {&settings_.imu_topic, Role::Imu},
                                                        {&settings_.lidar_topic, Role::Lidar},
                                                        {&settings_.gnss_topic, Role::Gnss}};
  std::vector<std::string> names;
  for (const auto& [topic, role] : topics) {
    if (topic->empty()) continue;
    roles_[*topic] = role;
    names.push_back(*topic);
  }
  view_ = std::make_unique<rosbag::View>(*bag_, rosbag::TopicQuery(names));
  try {
    it_ = view_->begin();
    end_ = view_->end();
  } catch (const std::exception& e) {
    throw sensors::DatasetError(settings_.path + ": cannot read the bag's messages: " + e.what());
  }
}

MeasurementPtr BagStream::next() {
  for (;;) {
    if (MeasurementPtr m = order_.pop(horizon())) {
      if (order_.forced_releases() > forced_reported_) {
        forced_reported_ = order_.forced_releases();
        diag_.warn("buffer", "more than " + std::to_string(order_.max_bytes() >> 20) +
                                 " MiB waiting for stamp order; released the measurement at " + format_stamp(m->stamp) +
                                 " early (header stamps far ahead of receive times? try use_header_stamp: false)");
      }
      return m;
    }
    if (exhausted_) return nullptr;
    read_one();
  }
}

Timestamp BagStream::horizon() const {
  if (exhausted_) return std::numeric_limits<Timestamp>::max();
  // A left image still waiting for its right one will be published at its own stamp.
  const auto left = pairer_.oldest_left();
  return left ? std::min(future_bound_, *left) : future_bound_;
}

void BagStream::read_one() {
  try {
    if (it_ == end_) {
      exhausted_ = true;
    } else {
      const rosbag::MessageInstance& m = *it_;
      const Timestamp receive = to_stamp(m.getTime());
      convert(m, roles_.at(m.getTopic()), receive);
      future_bound_ =
          std::max(future_bound_, settings_.use_header_stamp ? receive - settings_.reorder_window : receive);
      report_unmatched(pairer_.expire(future_bound_));
      ++it_;
    }
  } catch (const std::exception& e) {
    diag_.warn("read", settings_.path + ": cannot read further (" + e.what() + "); the stream ends here");
    exhausted_ = true;
  }
  if (exhausted_) report_unmatched(pairer_.flush());
}

template <class Msg>
boost::shared_ptr<Msg> BagStream::instantiate(const rosbag::MessageInstance& m, const char* type) {
  const Timestamp receive = to_stamp(m.getTime());
  if (m.getDataType() != type) {
    skip("type", m.getTopic(), receive, "message type " + m.getDataType() + ", expected " + type, true);
    return nullptr;
  }
  if (m.getMD5Sum() != ros::message_traits::md5sum<Msg>()) {
    skip("type", m.getTopic(), receive,
         std::string(type) + " with another definition (md5 " + m.getMD5Sum() + ", expected " +
             ros::message_traits::md5sum<Msg>() + ")",
         true);
    return nullptr;
  }
  std::string error;
  try {
    auto msg = boost::make_shared<Msg>();
    if (decode(m, message_bytes_, *msg, error)) return msg;
  } catch (const std::exception& e) {
    error = e.what();
  }
  skip("decode", m.getTopic(), receive, std::string("cannot deserialize ") + type + ": " + error, true);
  return nullptr;
}

void BagStream::convert(const rosbag::MessageInstance& m, Role role, Timestamp receive) {
  const std::string& topic = m.getTopic();
  auto stamp_of = [&](const std_msgs::Header& h, Timestamp& stamp) {
    if (!settings_.use_header_stamp) {
      stamp = receive;
      return true;
    }
    stamp = to_stamp(h.stamp);
    if (stamp > 0) return true;
    skip("stamp", topic, receive, "header.stamp is zero (use_header_stamp: false stamps with receive times)", true);
    return false;
  };
  std::string error;
  Timestamp stamp = 0;
  switch (role) {
    case Role::Left:
    case Role::Right: {
      const auto msg = instantiate<sensor_msgs::Image>(m, kImageType);
      if (!msg || !stamp_of(msg->header, stamp)) return;
      if (auto image = to_gray(*msg, error)) return add_image(role, topic, stamp, std::move(*image));
      return skip("image", topic, stamp, error);
    }
    case Role::Imu: {
      const auto msg = instantiate<sensor_msgs::Imu>(m, kImuType);
      if (!msg || !stamp_of(msg->header, stamp)) return;
      if (auto sample = to_imu(*msg, error)) return publish(stamp, topic, channels_.imu, *sample);
      return skip("imu", topic, stamp, error);
    }
    case Role::Lidar: {
      const auto msg = instantiate<sensor_msgs::PointCloud2>(m, kCloudType);
      if (!msg || !stamp_of(msg->header, stamp)) return;
      if (auto cloud = to_cloud(*msg, error)) return publish(stamp, topic, channels_.lidar, std::move(*cloud));
      return skip("lidar", topic, stamp, error);
    }
    case Role::Gnss: {
      const auto msg = instantiate<sensor_msgs::NavSatFix>(m, kFixType);
      if (!msg || !stamp_of(msg->header, stamp)) return;
      if (auto fix = to_fix(*msg, settings_.gnss_default_sigma, error))
        return publish(stamp, topic, channels_.gnss, *fix);
      return skip("gnss", topic, stamp, error);
    }
  }
}

void BagStream::publish(Timestamp stamp, const std::string& topic, const std::string& channel, Payload payload) {
  if (order_.push(std::make_shared<const Measurement>(Measurement{stamp, channel, std::move(payload)}))) return;
  skip("late", topic, stamp,
       "older than the measurement already published at " + format_stamp(*order_.last_released()) +
           " (recorded more than reorder_window after its stamp)");
}

void BagStream::add_image(Role role, const std::string& topic, Timestamp stamp, Image image) {
  if (order_.last_released() && stamp < *order_.last_released())
    return skip("late", topic, stamp,
                "older than the measurement already published at " + format_stamp(*order_.last_released()) +
                    " (recorded more than reorder_window after its stamp)");
  const auto side = role == Role::Left ? StereoPairer::Side::Left : StereoPairer::Side::Right;
  auto pair = pairer_.add(side, stamp, std::move(image));
  if (!pair) return;
  const Image &l = pair->images.left, &r = pair->images.right;
  if (l.width != r.width || l.height != r.height)
    return skip("stereo", settings_.left_topic, pair->stamp,
                "left image " + std::to_string(l.width) + "x" + std::to_string(l.height) + " and right image " +
                    std::to_string(r.width) + "x" + std::to_string(r.height) + " differ in size");
  publish(pair->stamp, settings_.left_topic, channels_.stereo, std::move(pair->images));
}

void BagStream::report_unmatched(const std::vector<StereoPairer::Unmatched>& frames) {
  for (const auto& f : frames) {
    const bool left = f.side == StereoPairer::Side::Left;
    skip("unmatched", left ? settings_.left_topic : settings_.right_topic, f.stamp,
         std::string("no ") + (left ? "right" : "left") + " image within stereo_tolerance (" +
             format_number(to_seconds(settings_.stereo_tolerance) * 1e3) + " ms)");
  }
}

void BagStream::skip(const std::string& kind, const std::string& topic, Timestamp stamp, const std::string& why,
                     bool received) {
  diag_.count("skipped_messages");
  diag_.warn(kind, topic + (received ? " received at " : " at ") + format_stamp(stamp) + ": " + why + "; skipped");
}

}  // namespace lvio::ros1
