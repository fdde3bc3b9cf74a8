// sensor_msgs → lvio conversions, message by message: encodings, cloud layouts, IMU, NavSatFix.
#include <gtest/gtest.h>

#include "bag_writer.hpp"
#include "lvio/ros1/conversions.hpp"

namespace lvio::ros1::test {
namespace {

using sensor_msgs::PointField;
constexpr Timestamp kStamp = 1'650'000'000'250'000'000;

TEST(ImageConversion, Mono8IsCopiedRowByRowSkippingPadding) {
  auto msg = mono8_image(kStamp, 5, 3, 40);
  // Re-lay the rows with 3 bytes of padding each.
  std::vector<std::uint8_t> padded;
  for (int r = 0; r < 3; ++r) {
    padded.insert(padded.end(), msg.data.begin() + r * 5, msg.data.begin() + r * 5 + 5);
    padded.insert(padded.end(), {9, 9, 9});
  }
  msg.data = padded;
  msg.step = 8;
  std::string error;
  const auto img = to_gray(msg, error);
  ASSERT_TRUE(img) << error;
  EXPECT_EQ(img->width, 5);
  EXPECT_EQ(img->height, 3);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 5; ++c) EXPECT_EQ(img->pixels[static_cast<std::size_t>(r * 5 + c)], mono_pattern(40, r, c));
}

TEST(ImageConversion, ColourEncodingsGiveTheSameGray) {
  for (const std::string enc : {"rgb8", "bgr8", "rgba8", "bgra8"}) {
    std::string error;
    const auto img = to_gray(colour_image(kStamp, 7, 4, 11, enc, enc.size() == 5 ? 0 : 2), error);
    ASSERT_TRUE(img) << enc << ": " << error;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 7; ++c)
        EXPECT_NEAR(img->pixels[static_cast<std::size_t>(r * 7 + c)], luma(rgb_pattern(11, r, c)), 1.0)
            << enc << " " << r << " " << c;
  }
}

TEST(ImageConversion, Mono16IsScaledAndByteOrderRespected) {
  for (const bool big_endian : {false, true}) {
    sensor_msgs::Image m;
    m.width = 3;
    m.height = 1;
    m.encoding = "mono16";
    m.step = 6;
    m.is_bigendian = big_endian;
    const std::uint16_t values[] = {0, 256 * 200 + 10, 65535};
    for (std::uint16_t v : values) {
      const std::uint8_t hi = static_cast<std::uint8_t>(v >> 8), lo = static_cast<std::uint8_t>(v & 0xff);
      m.data.push_back(big_endian ? hi : lo);
      m.data.push_back(big_endian ? lo : hi);
    }
    std::string error;
    const auto img = to_gray(m, error);
    ASSERT_TRUE(img) << error;
    EXPECT_EQ(img->pixels, (std::vector<std::uint8_t>{0, 200, 255})) << "big endian " << big_endian;
  }
}

TEST(ImageConversion, UnusableImagesAreRefusedWithAReason) {
  std::string error;
  auto m = mono8_image(kStamp, 4, 4, 0);
  m.encoding = "bayer_rggb8";
  EXPECT_FALSE(to_gray(m, error));
  EXPECT_NE(error.find("unsupported image encoding 'bayer_rggb8'"), std::string::npos) << error;
  m = mono8_image(kStamp, 4, 4, 0);
  m.data.resize(15);
  EXPECT_FALSE(to_gray(m, error));
  EXPECT_NE(error.find("too short"), std::string::npos) << error;
  m = colour_image(kStamp, 4, 4, 0, "bgr8", 0);
  m.step = 8;  // less than 4 pixels of 3 bytes
  EXPECT_FALSE(to_gray(m, error));
  m = mono8_image(kStamp, 4, 4, 0);
  m.width = 0;
  EXPECT_FALSE(to_gray(m, error));
  EXPECT_NE(error.find("0x4"), std::string::npos) << error;
}

TEST(CloudConversion, HesaiAbsoluteTimestampsBecomeOffsetsFromTheHeader) {
  // PandarXT layout: x y z intensity (float32), timestamp (float64, absolute s) at 24, ring (uint16) at 32.
  CloudBuilder b(kStamp, 48, 3, 1);
  b.field("x", 0, PointField::FLOAT32).field("y", 4, PointField::FLOAT32).field("z", 8, PointField::FLOAT32);
  b.field("intensity", 16, PointField::FLOAT32).field("timestamp", 24, PointField::FLOAT64);
  b.field("ring", 32, PointField::UINT16);
  const double header_s = 1'650'000'000.25;
  for (std::size_t i = 0; i < 3; ++i) {
    b.set<float>(i, 0, 1.0f + static_cast<float>(i));
    b.set<double>(i, 24, header_s + 0.01 * static_cast<double>(i) - 0.002);
    b.set<std::uint16_t>(i, 32, static_cast<std::uint16_t>(31 - i));
  }
  std::string error;
  const auto cloud = to_cloud(b.msg(), error);
  ASSERT_TRUE(cloud) << error;
  ASSERT_EQ(cloud->points.size(), 3u);
  EXPECT_TRUE(cloud->has_time);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(cloud->points[i].time_offset, 0.01 * static_cast<double>(i) - 0.002, 1e-6);  // float64 s ~ 2e-7
    EXPECT_EQ(cloud->points[i].ring, static_cast<std::int16_t>(31 - i));
  }
  EXPECT_LT(cloud->points[0].time_offset, 0.0f);
}

TEST(CloudConversion, XyzOnlyCloudsHaveNoTimeAndNoRing) {
  CloudBuilder b(kStamp, 12, 2, 1);
  b.field("x", 0, PointField::FLOAT32).field("y", 4, PointField::FLOAT32).field("z", 8, PointField::FLOAT32);
  b.set<float>(1, 8, -2.5f);
  std::string error;
  const auto cloud = to_cloud(b.msg(), error);
  ASSERT_TRUE(cloud) << error;
  EXPECT_FALSE(cloud->has_time);
  EXPECT_FALSE(cloud->has_ring);
  EXPECT_EQ(cloud->points[1].z, -2.5f);
  EXPECT_EQ(cloud->points[1].ring, -1);
  EXPECT_TRUE(std::isnan(cloud->points[1].time_offset));
  EXPECT_EQ(cloud->points[1].intensity, 0.0f);
}

TEST(CloudConversion, BigEndianCloudsAreSwapped) {
  CloudBuilder b(kStamp, 16, 1, 1);
  b.field("x", 0, PointField::FLOAT32).field("y", 4, PointField::FLOAT32).field("z", 8, PointField::FLOAT32);
  b.field("t", 12, PointField::UINT32);
  auto put_be = [&](std::uint32_t offset, std::uint32_t bits) {
    for (int k = 0; k < 4; ++k)
      b.msg().data[offset + static_cast<std::uint32_t>(k)] = static_cast<std::uint8_t>(bits >> (24 - 8 * k));
  };
  float x = 3.25f;
  std::uint32_t bits;
  std::memcpy(&bits, &x, 4);
  put_be(0, bits);
  put_be(12, 50'000'000);
  b.msg().is_bigendian = true;
  std::string error;
  const auto cloud = to_cloud(b.msg(), error);
  ASSERT_TRUE(cloud) << error;
  EXPECT_EQ(cloud->points[0].x, 3.25f);
  EXPECT_FLOAT_EQ(cloud->points[0].time_offset, 0.05f);
}

TEST(CloudConversion, BrokenLayoutsAreRefused) {
  std::string error;
  auto cloud = liosam_cloud(kStamp, 4, 4, 0.1, -1, -1);
  cloud.fields.erase(cloud.fields.begin() + 1);  // no y
  EXPECT_FALSE(to_cloud(cloud, error));
  EXPECT_NE(error.find("no float32/float64 field 'y'"), std::string::npos) << error;

  cloud = liosam_cloud(kStamp, 4, 4, 0.1, -1, -1);
  cloud.data.resize(cloud.data.size() - 1);
  EXPECT_FALSE(to_cloud(cloud, error));
  EXPECT_NE(error.find("does not hold 16x1 points of 32 bytes"), std::string::npos) << error;

  cloud = liosam_cloud(kStamp, 4, 4, 0.1, -1, -1);
  cloud.fields[5].offset = 30;  // a float32 "time" at 30 runs past the 32-byte point
  EXPECT_FALSE(to_cloud(cloud, error));
  EXPECT_NE(error.find("field 'time'"), std::string::npos) << error;

  cloud = liosam_cloud(kStamp, 4, 4, 0.1, -1, -1);
  cloud.fields[4].datatype = PointField::FLOAT32;  // a float ring
  EXPECT_FALSE(to_cloud(cloud, error));

  cloud = liosam_cloud(kStamp, 1, 1, 0.1, 0, 0);  // its only point is NaN
  EXPECT_FALSE(to_cloud(cloud, error));
  EXPECT_NE(error.find("no point with finite coordinates"), std::string::npos) << error;
}

TEST(ImuConversion, CopiesAccelAndGyroAndRefusesNaN) {
  std::string error;
  const auto s = to_imu(imu_msg(kStamp, {0.1, -0.2, 9.7}, {0.01, 0.02, -0.03}), error);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->accel, Eigen::Vector3d(0.1, -0.2, 9.7));
  EXPECT_EQ(s->gyro, Eigen::Vector3d(0.01, 0.02, -0.03));
  EXPECT_FALSE(to_imu(imu_msg(kStamp, {0, 0, 9.8}, {0, std::nan(""), 0}), error));
  EXPECT_FALSE(to_imu(imu_msg(kStamp, {0, 0, INFINITY}, {0, 0, 0}), error));
  EXPECT_EQ(error, "non-finite IMU sample");
}

TEST(FixConversion, StatusAndCovarianceTypes) {
  using sensor_msgs::NavSatFix;
  using sensor_msgs::NavSatStatus;
  std::string error;
  const std::array<double, 9> cov = {2, 0.5, 0, 0.5, 3, 0, 0, 0, 9};
  auto f =
      to_fix(fix_msg(kStamp, 48.1, 11.5, 520, NavSatStatus::STATUS_GBAS_FIX, NavSatFix::COVARIANCE_TYPE_KNOWN, cov),
             5.0, error);
  ASSERT_TRUE(f) << error;
  EXPECT_EQ(f->status, GnssStatus::Dgps);
  EXPECT_EQ(f->covariance_enu(0, 1), 0.5);
  EXPECT_EQ(f->covariance_enu(2, 2), 9);
  EXPECT_EQ(f->satellites, 0);

  f = to_fix(
      fix_msg(kStamp, 48.1, 11.5, 520, NavSatStatus::STATUS_SBAS_FIX, NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN, cov),
      5.0, error);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->status, GnssStatus::Sbas);
  EXPECT_EQ(f->covariance_enu(0, 1), 0.0);  // only the diagonal is known
  EXPECT_EQ(f->covariance_enu(1, 1), 3.0);

  f = to_fix(fix_msg(kStamp, -33.9, 151.2, 40, NavSatStatus::STATUS_NO_FIX, NavSatFix::COVARIANCE_TYPE_UNKNOWN, {}),
             4.0, error);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->status, GnssStatus::NoFix);
  EXPECT_EQ(f->covariance_enu, Eigen::Matrix3d::Identity() * 16.0);  // gnss_default_sigma²

  EXPECT_FALSE(
      to_fix(fix_msg(kStamp, 48, 11, 500, NavSatStatus::STATUS_FIX, NavSatFix::COVARIANCE_TYPE_KNOWN, {}), 5.0, error));
  EXPECT_NE(error.find("not symmetric positive definite"), std::string::npos) << error;
  // Found by fuzz_ros_messages: a "known" covariance that is not symmetric, or not positive definite.
  for (const std::array<double, 9>& c : {std::array<double, 9>{4, 1, 0, 0, 4, 0, 0, 0, 9},
                                         std::array<double, 9>{1, 2, 0, 2, 1, 0, 0, 0, 1}}) {
    EXPECT_FALSE(to_fix(fix_msg(kStamp, 48, 11, 500, NavSatStatus::STATUS_FIX, NavSatFix::COVARIANCE_TYPE_KNOWN, c),
                        5.0, error));
    EXPECT_NE(error.find("not symmetric positive definite"), std::string::npos) << error;
  }
  // A file's rounding leaves a covariance a little asymmetric: accepted, and made exactly symmetric.
  f = to_fix(fix_msg(kStamp, 48, 11, 500, NavSatStatus::STATUS_FIX, NavSatFix::COVARIANCE_TYPE_KNOWN,
                     {4, 1 + 1e-12, 0, 1, 4, 0, 0, 0, 9}),
             5.0, error);
  ASSERT_TRUE(f) << error;
  EXPECT_EQ(f->covariance_enu, f->covariance_enu.transpose());
  EXPECT_FALSE(to_fix(fix_msg(kStamp, 48, 11, 500, 5, NavSatFix::COVARIANCE_TYPE_UNKNOWN, {}), 5.0, error));
  EXPECT_EQ(error, "unknown fix status 5");
  EXPECT_FALSE(to_fix(fix_msg(kStamp, 95, 11, 500, 0, NavSatFix::COVARIANCE_TYPE_UNKNOWN, {}), 5.0, error));
  EXPECT_NE(error.find("out of range"), std::string::npos) << error;
  EXPECT_FALSE(to_fix(fix_msg(kStamp, 48, 11, std::nan(""), 0, NavSatFix::COVARIANCE_TYPE_UNKNOWN, {}), 5.0, error));
  EXPECT_NE(error.find("NaN"), std::string::npos) << error;
}

TEST(Stamps, RosTimeToNanoseconds) {
  EXPECT_EQ(to_stamp(ros::Time(1'600'000'000, 123'456'789)), 1'600'000'000'123'456'789);
  EXPECT_EQ(to_stamp(ros_time(kStamp)), kStamp);
}

}  // namespace
}  // namespace lvio::ros1::test
