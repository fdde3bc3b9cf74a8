#pragma once
// Deserializes the four sensor_msgs types the bag source reads, from a message's serialized bytes, after checking
// that every string and array length in them fits in the bytes that follow. roscpp's deserializer resizes a
// vector to the length it reads before it looks at the data, so one corrupt length field in a bag is a 4 GiB
// allocation; here it is an error naming the field.
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <rosbag/message_instance.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstdint>
#include <string>
#include <vector>

namespace lvio::ros1 {

// True and `out` filled, or false and `error` saying which field does not fit. Trailing bytes are ignored, as
// roscpp ignores them.
bool decode(std::vector<std::uint8_t>& bytes, sensor_msgs::Image& out, std::string& error);
bool decode(std::vector<std::uint8_t>& bytes, sensor_msgs::PointCloud2& out, std::string& error);
bool decode(std::vector<std::uint8_t>& bytes, sensor_msgs::Imu& out, std::string& error);
bool decode(std::vector<std::uint8_t>& bytes, sensor_msgs::NavSatFix& out, std::string& error);

// A bag message of type Msg (the caller has checked its type and md5), copied into `bytes` and decoded as above.
// Reading the bag may throw rosbag's exceptions; they are left to the caller, which knows the bag.
template <class Msg>
bool decode(const rosbag::MessageInstance& m, std::vector<std::uint8_t>& bytes, Msg& out, std::string& error) {
  bytes.resize(m.size());
  ros::serialization::OStream stream(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(stream);
  return decode(bytes, out, error);
}

}  // namespace lvio::ros1
