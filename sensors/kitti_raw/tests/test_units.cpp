// Parsers and formulas on hand-made input: stamps, OXTS packets, GNSS status, ring and sweep time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "lvio/kitti_raw/oxts.hpp"
#include "lvio/kitti_raw/oxts_pose.hpp"
#include "lvio/kitti_raw/timestamps.hpp"
#include "lvio/kitti_raw/velodyne.hpp"

namespace lvio::kitti_raw {
namespace {

TEST(KittiStamp, ParsesUtcExactlyToTheNanosecond) {
  Timestamp t = 0;
  // 2011-09-26 13:10:51 UTC is 1317042651 s (Python: calendar.timegm((2011, 9, 26, 13, 10, 51, 0, 0, 0))).
  ASSERT_TRUE(parse_kitti_stamp("2011-09-26 13:10:51.175862102", t));
  EXPECT_EQ(t, 1317042651175862102LL);
  ASSERT_TRUE(parse_kitti_stamp("2011-09-26 13:10:51.1", t));
  EXPECT_EQ(t, 1317042651100000000LL);
  ASSERT_TRUE(parse_kitti_stamp("  2011-09-26 13:10:51  ", t));
  EXPECT_EQ(t, 1317042651000000000LL);
  ASSERT_TRUE(parse_kitti_stamp("2011-09-26 13:10:51.999999999", t));
  EXPECT_EQ(t, 1317042651999999999LL);
}

TEST(KittiStamp, RejectsMalformedText) {
  Timestamp t = 0;
  for (const char* bad :
       {"", "2011-09-26", "2011-09-26T13:10:51.1", "2011-13-26 13:10:51.1", "2011-02-31 13:10:51.1",
        "2011-09-26 13:10:51.", "2011-09-26 13:10:51.1234567890", "2011-09-26 13:10:51.12a", "1317042651.175862102",
        // Beyond what nanoseconds in 64 bits hold (found by fuzz_kitti_timestamps: a signed overflow).
        "4022-09-26 13:10:51.1", "2263-01-01 00:00:00", "1500-01-01 00:00:00"})
    EXPECT_FALSE(parse_kitti_stamp(bad, t)) << bad;
  EXPECT_TRUE(parse_kitti_stamp("2261-12-31 23:59:59", t));
}

TEST(KittiStamp, FrameFileNamesHaveTenDigits) {
  EXPECT_EQ(frame_file("/d/image_00", 42, ".png"), "/d/image_00/data/0000000042.png");
}

const char* const kPacket =
    "49.013141872681 8.4378138518088 114.06644439697 -0.000229 0.009947 1.8456953267949 11.375996992995 "
    "-3.290687456108 11.842084178285 -0.083632098803428 0.040323535587709 -0.43999459306673 0.088955239453583 "
    "9.663174859472 -0.35754827095883 0.090143876653998 9.6666150394393 -0.0022083457830958 0.025055454998679 "
    "0.0062110895146255 -0.0021447310313027 0.025057189512882 0.006226415927148 0.14961617559609 0.031827660925679 "
    "4 8 4 4 0";

TEST(KittiOxtsPacket, ParsesAllThirtyFields) {
  std::string error;
  const auto p = parse_oxts_line(kPacket, "x.txt:1", error);
  ASSERT_TRUE(p) << error;
  EXPECT_DOUBLE_EQ(p->lat, 49.013141872681);
  EXPECT_DOUBLE_EQ(p->yaw, 1.8456953267949);
  EXPECT_DOUBLE_EQ(p->vf, 11.842084178285);
  EXPECT_DOUBLE_EQ(p->az, 9.663174859472);
  EXPECT_DOUBLE_EQ(p->au, 9.6666150394393);
  EXPECT_DOUBLE_EQ(p->wz, 0.0062110895146255);
  EXPECT_DOUBLE_EQ(p->wu, 0.006226415927148);
  EXPECT_DOUBLE_EQ(p->pos_accuracy, 0.14961617559609);
  EXPECT_DOUBLE_EQ(p->vel_accuracy, 0.031827660925679);
  EXPECT_EQ(p->navstat, 4);
  EXPECT_EQ(p->numsats, 8);
  EXPECT_EQ(p->posmode, 4);
  EXPECT_EQ(p->velmode, 4);
  EXPECT_EQ(p->orimode, 0);
  const ImuSample imu = to_imu(*p);
  EXPECT_EQ(imu.accel, Eigen::Vector3d(p->ax, p->ay, p->az));
  EXPECT_EQ(imu.gyro, Eigen::Vector3d(p->wx, p->wy, p->wz));
  const GnssFix fix = to_gnss(*p);
  EXPECT_EQ(fix.status, GnssStatus::Dgps);
  EXPECT_EQ(fix.satellites, 8);
  EXPECT_DOUBLE_EQ(fix.covariance_enu(0, 0), p->pos_accuracy * p->pos_accuracy);
  EXPECT_DOUBLE_EQ(fix.covariance_enu(2, 2), p->pos_accuracy * p->pos_accuracy);
  EXPECT_EQ(fix.covariance_enu(0, 1), 0.0);
}

TEST(KittiOxtsPacket, RejectsNanShortAndNonIntegerPackets) {
  std::string error;
  std::string nan = kPacket;
  nan.replace(0, 15, "nan");
  EXPECT_FALSE(parse_oxts_line(nan, "a.txt:1", error));
  EXPECT_EQ(error, "a.txt:1: field lat is not finite");
  EXPECT_FALSE(parse_oxts_line("1 2 3", "b.txt:1", error));
  EXPECT_NE(error.find("b.txt:1: expected the 30 OXTS fields"), std::string::npos) << error;
  std::string frac = kPacket;
  frac.replace(frac.size() - 1, 1, "0.5");
  EXPECT_FALSE(parse_oxts_line(frac, "c.txt:1", error));
  EXPECT_EQ(error, "c.txt:1: field orimode must be a whole number from 0 to 1000");
  // Found by fuzz_kitti_oxts: a status code beyond int was an undefined cast.
  std::string huge = kPacket;
  huge.replace(huge.size() - 1, 1, "3.3e89");
  EXPECT_FALSE(parse_oxts_line(huge, "e.txt:1", error));
  EXPECT_EQ(error, "e.txt:1: field orimode must be a whole number from 0 to 1000");
  EXPECT_FALSE(parse_oxts_line(std::string(kPacket) + " x", "d.txt:1", error));
  EXPECT_NE(error.find("d.txt:1"), std::string::npos);
}

TEST(KittiOxtsPacket, GnssStatusFollowsPositionModeAndSatellites) {
  EXPECT_EQ(gnss_status(0, 10), GnssStatus::NoFix);
  EXPECT_EQ(gnss_status(1, 10), GnssStatus::NoFix);
  EXPECT_EQ(gnss_status(3, 10), GnssStatus::Single);
  EXPECT_EQ(gnss_status(7, 10), GnssStatus::Sbas);
  EXPECT_EQ(gnss_status(4, 10), GnssStatus::Dgps);
  EXPECT_EQ(gnss_status(5, 10), GnssStatus::RtkFloat);
  EXPECT_EQ(gnss_status(6, 10), GnssStatus::RtkFixed);
  EXPECT_EQ(gnss_status(16, 10), GnssStatus::RtkFixed);
  EXPECT_EQ(gnss_status(6, 3), GnssStatus::NoFix);
  EXPECT_EQ(gnss_status(99, 10), GnssStatus::NoFix);
}

TEST(KittiOxtsFormula, MercatorAndRotationFollowTheDevkitFormulas) {
  const double lat = 49.0, lon = 8.4, scale = std::cos(49.0 * M_PI / 180.0);
  EXPECT_DOUBLE_EQ(mercator_scale(lat), scale);
  const Eigen::Vector2d m = lat_lon_to_mercator(lat, lon, scale);
  EXPECT_DOUBLE_EQ(m.x(), scale * lon * M_PI * 6378137.0 / 180.0);
  EXPECT_DOUBLE_EQ(m.y(), scale * 6378137.0 * std::log(std::tan((90.0 + lat) * M_PI / 360.0)));
  // Rz(yaw) Ry(pitch) Rx(roll): the body x axis is the heading, rotated by yaw about up (0 = east, + = CCW).
  const Eigen::Matrix3d R = oxts_rotation(0.0, 0.0, M_PI / 2);
  EXPECT_NEAR((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
  const Eigen::Matrix3d Rp = oxts_rotation(0.0, 0.1, 0.0);  // positive pitch = front down
  EXPECT_LT((Rp * Eigen::Vector3d::UnitX()).z(), 0.0);
  const Eigen::Matrix3d Rr = oxts_rotation(0.1, 0.0, 0.0);  // positive roll = left side up
  EXPECT_GT((Rr * Eigen::Vector3d::UnitY()).z(), 0.0);
  const Eigen::Matrix3d Ra = oxts_rotation(0.1, 0.2, 0.3);
  const Eigen::Matrix3d Rb =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  EXPECT_NEAR((Ra - Rb).norm(), 0.0, 1e-15);
}

TEST(KittiOxtsFormula, InterpolationIsLinearInPositionAndSlerpInRotation) {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  b.translation() = Eigen::Vector3d(2, 4, -6);
  b.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d m = interpolate_pose(a, b, 0.25);
  EXPECT_NEAR((m.translation() - Eigen::Vector3d(0.5, 1, -1.5)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(Eigen::AngleAxisd(m.linear()).angle(), 0.1, 1e-12);
}

TEST(KittiVelodyne, RingFollowsTheRangeImageModel) {
  auto at_elevation = [](double deg) {
    return ring_of(10 * std::cos(deg * M_PI / 180), 0, 10 * std::sin(deg * M_PI / 180));
  };
  EXPECT_EQ(at_elevation(-24.9), 0);
  EXPECT_EQ(at_elevation(-24.9 + 10 * 0.427), 10);
  EXPECT_EQ(at_elevation(-24.9 + 10.4 * 0.427), 10);
  EXPECT_EQ(at_elevation(-24.9 + 10.6 * 0.427), 11);
  EXPECT_EQ(at_elevation(-24.9 + 63 * 0.427), 63);
  EXPECT_EQ(at_elevation(-40), 0);
  EXPECT_EQ(at_elevation(10), 63);
}

TEST(KittiVelodyne, RingMatchesTheElevationFormulaOnAWholeSweep) {
  // make_cloud compares tangents; the header's formula takes the elevation's atan2. They agree on every point not
  // within rounding of a ring boundary, including the clamped ones far above and below the beams.
  const RingModel model;
  std::vector<LidarPoint> points;
  for (int i = 0; i < 20000; ++i) {
    const double azimuth = 0.37 * i, elevation_deg = -40 + 55.0 * ((i * 7919) % 20000) / 20000.0;
    const double range = 2 + (i % 97);
    LidarPoint p;
    p.x = static_cast<float>(range * std::cos(elevation_deg * M_PI / 180) * std::cos(azimuth));
    p.y = static_cast<float>(range * std::cos(elevation_deg * M_PI / 180) * std::sin(azimuth));
    p.z = static_cast<float>(range * std::sin(elevation_deg * M_PI / 180));
    points.push_back(p);
  }
  const PointCloud cloud = make_cloud(points, std::nullopt, model);
  int compared = 0;
  for (const LidarPoint& p : cloud.points) {
    const double rows = (std::atan2(p.z, std::hypot(p.x, p.y)) * 180 / M_PI - model.bottom_angle_deg) /
                        model.vertical_resolution_deg;
    if (std::abs(rows - std::floor(rows) - 0.5) < 1e-6) continue;
    EXPECT_EQ(p.ring, static_cast<int>(std::clamp(std::round(rows), 0.0, model.rows - 1.0)));
    ++compared;
  }
  EXPECT_GT(compared, 19900);
}

TEST(KittiVelodyne, TimeOffsetSweepsClockwiseFromTheRear) {
  const SweepTiming sweep{-0.05, 0.05};
  EXPECT_NEAR(time_offset_of(10, 0, sweep), 0.0, 1e-12);       // forward: the stamp
  EXPECT_NEAR(time_offset_of(0, 10, sweep), -0.025, 1e-12);    // left: a quarter turn before
  EXPECT_NEAR(time_offset_of(0, -10, sweep), 0.025, 1e-12);    // right: a quarter turn after
  EXPECT_NEAR(time_offset_of(-10, 1e-9, sweep), -0.05, 1e-9);  // rear, left side: start of the sweep
  EXPECT_NEAR(time_offset_of(-10, -1e-9, sweep), 0.05, 1e-9);  // rear, right side: end of the sweep
}

}  // namespace
}  // namespace lvio::kitti_raw
