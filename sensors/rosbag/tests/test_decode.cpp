// Decoding with lengths checked: every message type round-trips, and a corrupt length is an error naming the
// field, not an allocation of the length it claims.
#include <gtest/gtest.h>
#include <ros/serialization.h>

#include <cstring>

#include "bag_writer.hpp"
#include "lvio/ros1/decode.hpp"

namespace lvio::ros1::test {
namespace {

template <class Msg>
std::vector<std::uint8_t> serialize(const Msg& m) {
  std::vector<std::uint8_t> bytes(ros::serialization::serializationLength(m));
  ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::serialize(out, m);
  return bytes;
}

void put_u32(std::vector<std::uint8_t>& bytes, std::size_t at, std::uint32_t v) {
  std::memcpy(bytes.data() + at, &v, 4);
}

TEST(Decode, EveryTypeRoundTrips) {
  std::string error;
  auto image = mono8_image(1'650'000'000'000'000'000, 5, 3, 40);
  auto bytes = serialize(image);
  sensor_msgs::Image img;
  ASSERT_TRUE(decode(bytes, img, error)) << error;
  EXPECT_EQ(img.data, image.data);
  EXPECT_EQ(img.encoding, "mono8");

  sensor_msgs::PointCloud2 cloud;
  cloud.height = 1;
  cloud.width = 2;
  cloud.fields.resize(2);
  cloud.fields[0].name = "x";
  cloud.fields[1].name = "intensity";
  cloud.fields[1].offset = 4;
  cloud.point_step = 8;
  cloud.row_step = 16;
  cloud.data.assign(16, 7);
  bytes = serialize(cloud);
  sensor_msgs::PointCloud2 c;
  ASSERT_TRUE(decode(bytes, c, error)) << error;
  EXPECT_EQ(c.fields[1].name, "intensity");
  EXPECT_EQ(c.data, cloud.data);

  sensor_msgs::Imu imu;
  imu.linear_acceleration.z = 9.81;
  bytes = serialize(imu);
  sensor_msgs::Imu i;
  ASSERT_TRUE(decode(bytes, i, error)) << error;
  EXPECT_EQ(i.linear_acceleration.z, 9.81);

  sensor_msgs::NavSatFix fix;
  fix.latitude = 48.1;
  bytes = serialize(fix);
  sensor_msgs::NavSatFix f;
  ASSERT_TRUE(decode(bytes, f, error)) << error;
  EXPECT_EQ(f.latitude, 48.1);
}

TEST(Decode, ACorruptLengthIsAnErrorNotAnAllocation) {
  auto image = mono8_image(1'650'000'000'000'000'000, 5, 3, 40);
  auto bytes = serialize(image);
  // The data array's length is the uint32 before its 15 bytes, at the end of the message.
  put_u32(bytes, bytes.size() - 15 - 4, 0xFFFFFFFFu);
  sensor_msgs::Image img;
  std::string error;
  EXPECT_FALSE(decode(bytes, img, error));
  EXPECT_EQ(error, "data: needs 4294967295 bytes, 15 remain of the message's " + std::to_string(bytes.size()));
  EXPECT_TRUE(img.data.empty());

  bytes = serialize(image);
  put_u32(bytes, 12, 1000);  // header.frame_id's length
  EXPECT_FALSE(decode(bytes, img, error));
  EXPECT_EQ(error.rfind("header.frame_id: needs 1000 bytes", 0), 0u) << error;

  sensor_msgs::Imu imu;
  bytes = serialize(imu);
  bytes.resize(bytes.size() - 1);
  sensor_msgs::Imu i;
  EXPECT_FALSE(decode(bytes, i, error));
  EXPECT_EQ(error.rfind("orientation, rates, accelerations, covariances: needs 296 bytes", 0), 0u) << error;
}

}  // namespace
}  // namespace lvio::ros1::test
