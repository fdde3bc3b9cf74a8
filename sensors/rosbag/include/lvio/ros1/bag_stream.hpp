#pragma once
// Streams the configured topics of an open bag as measurements in stamp order. It reads lazily through one
// rosbag::View (receive-time order), converts each message, pairs stereo images and restores header-stamp order
// within the reorder window. A message that cannot be used is skipped with a warning naming its topic and stamp.
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lvio/ros1/settings.hpp"
#include "lvio/ros1/stamp_order.hpp"
#include "lvio/ros1/stereo_pairer.hpp"

namespace lvio::ros1 {

// The channel each role publishes on (the scheduler's names).
struct Channels {
  std::string stereo = "stereo", imu = "imu", lidar = "lidar", gnss = "gnss";
};

class BagStream {
 public:
  // Most memory the reorder buffer holds before it releases early.
  static constexpr std::size_t kMaxBufferedBytes = std::size_t{512} << 20;

  BagStream(std::unique_ptr<rosbag::Bag> bag, Settings settings, Channels channels, Diagnostics& diagnostics,
            std::size_t max_buffered_bytes = kMaxBufferedBytes);
  BagStream(const BagStream&) = delete;
  BagStream& operator=(const BagStream&) = delete;

  // The next measurement in stamp order; nullptr at the end of the bag.
  MeasurementPtr next();

 private:
  enum class Role { Left, Right, Imu, Lidar, Gnss };
  void read_one();
  void convert(const rosbag::MessageInstance& m, Role role, Timestamp receive);
  template <class Msg>
  boost::shared_ptr<Msg> instantiate(const rosbag::MessageInstance& m, const char* type);
  void publish(Timestamp stamp, const std::string& topic, const std::string& channel, Payload payload);
  void add_image(Role role, const std::string& topic, Timestamp stamp, Image image);
  void report_unmatched(const std::vector<StereoPairer::Unmatched>& frames);
  // Warns "<topic> at <stamp>: <why>; skipped" (or "received at" when only the receive time is known).
  void skip(const std::string& kind, const std::string& topic, Timestamp stamp, const std::string& why,
            bool received = false);
  Timestamp horizon() const;

  std::unique_ptr<rosbag::Bag> bag_;
  Settings settings_;
  Channels channels_;
  Diagnostics& diag_;
  std::map<std::string, Role> roles_;  // topic → role
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_, end_;
  bool exhausted_ = false;
  // No message still to read is stamped before this (receive times are non-decreasing; header stamps lag them
  // by at most the reorder window).
  Timestamp future_bound_ = std::numeric_limits<Timestamp>::min();
  StereoPairer pairer_;
  StampOrder order_;
  std::int64_t forced_reported_ = 0;
  std::vector<std::uint8_t> message_bytes_;  // the message being decoded, reused
};

}  // namespace lvio::ros1
