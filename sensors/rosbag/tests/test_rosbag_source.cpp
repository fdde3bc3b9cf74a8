// End to end: bags written with rosbag::Bag, read back through the rosbag source as the scheduler would (the
// plugin .so, configured through the SourceHarness), every field checked.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "drive_bag.hpp"
#include "lvio/host/plugin_loader.hpp"
#include "lvio/ros1/stamp_order.hpp"
#include "lvio_test/source_harness.hpp"

namespace lvio::ros1::test {
namespace {

using namespace drive;

// The plugin as fusion_host loads it.
struct LoadedSource {
  std::shared_ptr<PluginLibrary> library = PluginLoader({LVIO_PLUGIN_DIR}).load("rosbag", PluginKind::Source);
  std::unique_ptr<Source> source{library->entry().create_source()};
  PluginSpec spec = library->spec();
};

struct Output {
  std::vector<MeasurementPtr> all;
  std::map<std::string, std::vector<MeasurementPtr>> by_channel;
  const std::vector<MeasurementPtr>& on(const std::string& channel) const {
    static const std::vector<MeasurementPtr> none;
    auto it = by_channel.find(channel);
    return it == by_channel.end() ? none : it->second;
  }
};

Output run(lvio::test::SourceHarness& harness, LoadedSource& s, const std::string& yaml) {
  harness.configure(*s.source, s.spec, yaml);
  Output out;
  out.all = lvio::test::SourceHarness::drain(*s.source);
  for (const auto& m : out.all) out.by_channel[m->channel].push_back(m);
  return out;
}

std::int64_t warnings_of(const lvio::test::SourceHarness& h, const std::string& kind) {
  const auto entries = h.warnings().entries();
  auto it = entries.find("source." + kind);
  return it == entries.end() ? 0 : it->second.count;
}
std::string first_warning(const lvio::test::SourceHarness& h, const std::string& kind) {
  const auto entries = h.warnings().entries();
  auto it = entries.find("source." + kind);
  return it == entries.end() ? "" : it->second.first_message;
}

class DriveBag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    write_drive_bag(dir_->file("drive.bag"));
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string path() { return dir_->file("drive.bag"); }
  static TempDir* dir_;
};
TempDir* DriveBag::dir_ = nullptr;

TEST_F(DriveBag, EverythingComesOutInStampOrder) {
  lvio::test::SourceHarness h;
  LoadedSource s;
  const Output out = run(h, s, drive_config(path()));
  ASSERT_FALSE(out.all.empty());
  for (std::size_t i = 1; i < out.all.size(); ++i)
    ASSERT_LE(out.all[i - 1]->stamp, out.all[i]->stamp) << "measurement " << i << " on " << out.all[i]->channel;
  EXPECT_EQ(out.by_channel.size(), 4u);
  for (const auto& m : out.all) EXPECT_EQ(validate_measurement(*m), "") << m->channel << " " << m->stamp;
}

TEST_F(DriveBag, ImuSamplesAreExactAndTheBadOnesSkipped) {
  lvio::test::SourceHarness h;
  LoadedSource s;
  const Output out = run(h, s, drive_config(path()));
  const auto& imu = out.on("imu");
  ASSERT_EQ(imu.size(), static_cast<std::size_t>(kImuCount - 1));  // the NaN sample is gone, the late one too
  std::size_t i = 0;
  for (int k = 0; k < kImuCount; ++k) {
    if (k == kImuNan) continue;
    const auto& m = *imu[i++];
    ASSERT_EQ(m.stamp, imu_stamp(k));
    const auto& sample = std::get<ImuSample>(m.payload);
    EXPECT_EQ(sample.accel, imu_accel(k)) << k;
    EXPECT_EQ(sample.gyro, imu_gyro(k)) << k;
  }
  EXPECT_EQ(warnings_of(h, "imu"), 1);
  EXPECT_NE(first_warning(h, "imu").find("/imu0 at 1600000000.500000000 s: non-finite IMU sample"), std::string::npos)
      << first_warning(h, "imu");
  // The String from a second publisher and the IMU of another definition.
  EXPECT_EQ(warnings_of(h, "type"), 2);
  EXPECT_NE(first_warning(h, "type").find("/imu0 received at 1600000000.500333333 s: message type std_msgs/String, "
                                          "expected sensor_msgs/Imu"),
            std::string::npos)
      << first_warning(h, "type");
  EXPECT_EQ(warnings_of(h, "decode"), 1);
  EXPECT_NE(first_warning(h, "decode").find("/imu0 received at 1600000000.700200000 s: cannot deserialize"),
            std::string::npos)
      << first_warning(h, "decode");
  EXPECT_EQ(warnings_of(h, "late"), 1);
  EXPECT_NE(first_warning(h, "late").find("/imu0 at " + format_stamp(kImuLateStamp)), std::string::npos)
      << first_warning(h, "late");
}

TEST_F(DriveBag, StereoFramesArePairedByStampAndConvertedToGray) {
  lvio::test::SourceHarness h;
  LoadedSource s;
  const Output out = run(h, s, drive_config(path()));
  const auto& stereo = out.on("stereo");
  ASSERT_EQ(stereo.size(), static_cast<std::size_t>(kFrames - 2));
  std::size_t i = 0;
  for (int j = 0; j < kFrames; ++j) {
    if (j == kRightMissing || j == kRightBadEncoding) continue;
    const auto& m = *stereo[i++];
    ASSERT_EQ(m.stamp, left_stamp(j));  // the left image's stamp, not the right's
    const auto& pair = std::get<StereoImages>(m.payload);
    ASSERT_EQ(pair.left.width, kWidth);
    ASSERT_EQ(pair.left.height, kHeight);
    ASSERT_EQ(pair.right.width, kWidth);
    ASSERT_EQ(pair.right.height, kHeight);
    int worst = 0;
    for (int r = 0; r < kHeight; ++r)
      for (int c = 0; c < kWidth; ++c) {
        const auto idx = static_cast<std::size_t>(r * kWidth + c);
        ASSERT_EQ(pair.left.pixels[idx], mono_pattern(j, r, c)) << j << " " << r << " " << c;
        const double expected = luma(rgb_pattern(3 * j, r, c));
        worst = std::max(worst, static_cast<int>(std::abs(pair.right.pixels[idx] - expected) + 0.5));
      }
    EXPECT_LE(worst, 1) << "frame " << j;  // bgr8 read as BGR with its padded rows skipped
  }
  EXPECT_EQ(warnings_of(h, "image"), 1);
  EXPECT_NE(first_warning(h, "image")
                .find("/cam1/image_raw at " + format_stamp(right_stamp(kRightBadEncoding)) +
                      ": unsupported image encoding 'yuv422'"),
            std::string::npos)
      << first_warning(h, "image");
  EXPECT_EQ(warnings_of(h, "unmatched"), 2);
  EXPECT_NE(first_warning(h, "unmatched")
                .find("/cam0/image_raw at " + format_stamp(left_stamp(kRightMissing)) +
                      ": no right image within stereo_tolerance (3 ms)"),
            std::string::npos)
      << first_warning(h, "unmatched");
  EXPECT_EQ(s.source->frame_count(), std::optional<std::size_t>(kFrames));
}

TEST_F(DriveBag, TightToleranceLeavesEveryFrameUnmatched) {
  lvio::test::SourceHarness h;
  LoadedSource s;
  const Output out = run(h, s, drive_config(path(), "stereo_tolerance: 0.0005\n"));  // the jitter is 1 ms
  EXPECT_EQ(out.by_channel.count("stereo"), 0u);
  EXPECT_EQ(warnings_of(h, "unmatched"), kFrames + (kFrames - 2));  // every left, every usable right
  EXPECT_EQ(out.on("imu").size(), static_cast<std::size_t>(kImuCount - 1));
}

TEST_F(DriveBag, LioSamCloudsKeepRingTimeAndIntensity) {
  lvio::test::SourceHarness h;
  LoadedSource s;
  const Output out = run(h, s, drive_config(path()));
  const auto& lidar = out.on("lidar");
  ASSERT_EQ(lidar.size(), static_cast<std::size_t>(kScans));
  for (int j = 0; j < kScans; ++j) {
    const auto& m = *lidar[static_cast<std::size_t>(j)];
    ASSERT_EQ(m.stamp, scan_stamp(j));  // the header stamp, 130 ms before the bag received it
    const auto& cloud = std::get<PointCloud>(m.payload);
    EXPECT_TRUE(cloud.has_time);
    EXPECT_TRUE(cloud.has_ring);
    ASSERT_EQ(cloud.points.size(), static_cast<std::size_t>(kRings * kCols - 1));  // the NaN point is dropped
    std::size_t i = 0;
    for (int c = 0; c < kCols; ++c)
      for (int r = 0; r < kRings; ++r) {
        if (r == scan_nan_ring(j) && c == kScanNanCol) continue;
        const LidarPoint& p = cloud.points[i++];
        const TestPoint t = test_point(r, c);
        ASSERT_EQ(p.x, t.x);
        ASSERT_EQ(p.y, t.y);
        ASSERT_EQ(p.z, t.z);
        ASSERT_EQ(p.intensity, t.intensity);
        ASSERT_EQ(p.ring, r);
        ASSERT_EQ(p.time_offset, static_cast<float>(0.1 * c / kCols));
      }
  }
  EXPECT_FLOAT_EQ(std::get<PointCloud>(lidar[0]->payload).points.back().time_offset, 0.1f * (kCols - 1) / kCols);
  EXPECT_EQ(warnings_of(h, "lidar"), 0);
}

TEST_F(DriveBag, FixesAreSortedMappedAndTheNanOneSkipped) {
  lvio::test::SourceHarness h;
  LoadedSource s;
  const Output out = run(h, s, drive_config(path()));
  const auto& gnss = out.on("gnss");
  ASSERT_EQ(gnss.size(), static_cast<std::size_t>(kFixes - 1));
  const GnssStatus expected_status[] = {GnssStatus::NoFix, GnssStatus::Single, GnssStatus::Sbas, GnssStatus::Dgps};
  std::size_t i = 0;
  for (int k = 0; k < kFixes; ++k) {
    if (k == kFixNan) continue;
    const auto& m = *gnss[i++];
    ASSERT_EQ(m.stamp, fix_stamp(k));  // 5 and 6 were recorded in swapped order
    const auto& f = std::get<GnssFix>(m.payload);
    EXPECT_EQ(f.latitude_deg, fix_lat(k));
    EXPECT_EQ(f.longitude_deg, fix_lon(k));
    EXPECT_EQ(f.altitude_m, fix_alt(k));
    EXPECT_EQ(f.status, expected_status[k % 4]) << k;
    const auto cov = fix_cov(k);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(f.covariance_enu(r, c), cov[static_cast<std::size_t>(3 * r + c)]);
  }
  EXPECT_EQ(warnings_of(h, "gnss"), 1);
  EXPECT_NE(first_warning(h, "gnss").find("/gps/fix at " + format_stamp(fix_stamp(kFixNan)) +
                                          ": fix without a position (NaN latitude"),
            std::string::npos)
      << first_warning(h, "gnss");
  EXPECT_EQ(warnings_of(h, "stamp"), 1);
  EXPECT_NE(first_warning(h, "stamp")
                .find("/gps/fix received at " + format_stamp(kFixZeroReceive) + ": header.stamp is zero"),
            std::string::npos)
      << first_warning(h, "stamp");
}

TEST_F(DriveBag, ReceiveTimesInsteadOfHeaderStamps) {
  lvio::test::SourceHarness h;
  LoadedSource s;
  const Output out = run(h, s, drive_config(path(), "use_header_stamp: false\n"));
  for (std::size_t i = 1; i < out.all.size(); ++i) ASSERT_LE(out.all[i - 1]->stamp, out.all[i]->stamp);
  // Nothing is late in receive order, and the zero header stamp does not matter.
  EXPECT_EQ(out.on("imu").size(), static_cast<std::size_t>(kImuCount));
  EXPECT_EQ(out.on("gnss").size(), static_cast<std::size_t>(kFixes));
  EXPECT_EQ(warnings_of(h, "late"), 0);
  EXPECT_EQ(warnings_of(h, "stamp"), 0);
  const auto& lidar = out.on("lidar");
  ASSERT_EQ(lidar.size(), static_cast<std::size_t>(kScans));
  for (int j = 0; j < kScans; ++j) EXPECT_EQ(lidar[static_cast<std::size_t>(j)]->stamp, scan_receive(j));
  // Left and right are received 2 ms apart: still pairs, stamped with the left's receive time.
  const auto& stereo = out.on("stereo");
  ASSERT_EQ(stereo.size(), static_cast<std::size_t>(kFrames - 2));
  EXPECT_EQ(stereo[0]->stamp, left_stamp(0) + 20 * kMs);
  // Per-point times stay relative to the header stamp they were measured from.
  EXPECT_EQ(std::get<PointCloud>(lidar[1]->payload).points.front().time_offset, 0.0f);
}

TEST_F(DriveBag, OnlyTheConfiguredTopicsArePublished) {
  lvio::test::SourceHarness h;
  LoadedSource s;
  const Output out = run(h, s, "path: " + path() + "\nimu_topic: /imu0\n");
  ASSERT_EQ(out.by_channel.size(), 1u);
  EXPECT_EQ(out.by_channel.begin()->first, "imu");
  EXPECT_EQ(out.all.size(), static_cast<std::size_t>(kImuCount - 1));
  EXPECT_EQ(s.source->frame_count(), std::nullopt);
  const Calibration cal = s.source->calibration();
  EXPECT_EQ(cal.channels.count("imu"), 1u);
  EXPECT_EQ(cal.channels.count("stereo"), 0u);
  EXPECT_NEAR(cal.channels.at("imu").values.at("rate_hz"), 200.0, 1e-6);  // median receive interval, from the index
}

TEST_F(DriveBag, CalibrationComesFromTheParameters) {
  lvio::test::SourceHarness h;
  LoadedSource s;
  h.configure(*s.source, s.spec, drive_config(path()));
  const Calibration cal = s.source->calibration();
  EXPECT_EQ(cal.body_frame, "imu");
  ASSERT_EQ(cal.channels.size(), 4u);
  const ChannelCalibration& st = cal.channels.at("stereo");
  ASSERT_EQ(st.cameras.size(), 2u);
  EXPECT_EQ(st.cameras[0].fx, 458.654);
  EXPECT_EQ(st.cameras[0].cy, 248.375);
  EXPECT_EQ(st.cameras[1].cx, 379.999);
  EXPECT_EQ(st.cameras[0].width, kWidth);  // image sizes from the bag's first frames
  EXPECT_EQ(st.cameras[1].height, kHeight);
  EXPECT_TRUE(st.cameras[0].distorted);
  EXPECT_EQ(st.cameras[1].radtan[3], -3.55590700e-05);
  EXPECT_FALSE(st.rectified);
  EXPECT_NEAR(st.T_body_sensor(0, 1), -0.999880929698, 1e-9);
  EXPECT_NEAR(st.T_body_sensor.translation().y(), -0.064676986768, 1e-12);
  EXPECT_NEAR(st.T_left_right.translation().x(), 0.110073808127187, 1e-15);
  EXPECT_NEAR(st.values.at("baseline_m"), 0.11007, 1e-4);
  const ChannelCalibration& imu = cal.channels.at("imu");
  ASSERT_TRUE(imu.imu.has_value());
  EXPECT_EQ(imu.imu->gyro_noise_density, 0.00017);
  EXPECT_EQ(imu.imu->gyro_random_walk, 0.000019);
  EXPECT_GT(imu.imu->rate_hz, 190.0);
  EXPECT_TRUE(imu.T_body_sensor.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(cal.channels.at("lidar").T_body_sensor.translation(), Eigen::Vector3d(0.1, 0, 0.3));
  EXPECT_NEAR(cal.channels.at("lidar").values.at("rate_hz"), 10.0, 1e-9);
  EXPECT_NEAR(st.values.at("rate_hz"), 10.0, 1e-9);
  EXPECT_EQ(cal.channels.at("gnss").values.count("rate_hz"), 0u);
}

TEST(OusterBag, CompressedOrganizedCloudsWithNanosecondPointTimes) {
  TempDir dir;
  const std::string path = dir.file("ouster.bag");
  constexpr int kRingsO = 8, kColsO = 64, kScansO = 10;
  constexpr std::uint32_t kScanNs = 100'000'000;
  {
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Write);
    bag.setCompression(rosbag::compression::LZ4);
    for (int j = 0; j < kScansO; ++j) {
      const Timestamp stamp = kT0 + j * 100 * kMs;
      for (int k = 0; k < 10; ++k) {  // the sensor's own 100 Hz IMU
        const auto imu = imu_msg(stamp + k * 10 * kMs, {0, 0, 9.8}, {0, 0, 0.1 * k});
        bag.write("/os_cloud_node/imu", ros_time(stamp + k * 10 * kMs + kMs), imu);
      }
      bag.write("/os_cloud_node/points", ros_time(stamp + 110 * kMs), ouster_cloud(stamp, kRingsO, kColsO, kScanNs));
    }
  }
  lvio::test::SourceHarness h;
  LoadedSource s;
  const Output out =
      run(h, s, "path: " + path + "\nimu_topic: /os_cloud_node/imu\nlidar_topic: /os_cloud_node/points\n");
  EXPECT_EQ(out.on("imu").size(), static_cast<std::size_t>(kScansO * 10));
  const auto& lidar = out.on("lidar");
  ASSERT_EQ(lidar.size(), static_cast<std::size_t>(kScansO));
  for (std::size_t i = 1; i < out.all.size(); ++i) ASSERT_LE(out.all[i - 1]->stamp, out.all[i]->stamp);
  const auto& cloud = std::get<PointCloud>(lidar[3]->payload);
  EXPECT_EQ(lidar[3]->stamp, kT0 + 300 * kMs);
  EXPECT_TRUE(cloud.has_time);
  EXPECT_TRUE(cloud.has_ring);
  ASSERT_EQ(cloud.points.size(), static_cast<std::size_t>(kRingsO * kColsO));
  for (int r = 0; r < kRingsO; ++r)
    for (int c = 0; c < kColsO; ++c) {
      const LidarPoint& p = cloud.points[static_cast<std::size_t>(r * kColsO + c)];
      const TestPoint t = test_point(r, c);
      ASSERT_EQ(p.x, t.x);
      ASSERT_EQ(p.intensity, t.intensity);
      ASSERT_EQ(p.ring, r);  // uint8 ring
      const std::uint32_t t_ns = static_cast<std::uint32_t>(std::uint64_t{kScanNs} * c / kColsO);
      ASSERT_EQ(p.time_offset, static_cast<float>(t_ns * 1e-9));
    }
  EXPECT_NEAR(cloud.points[kColsO - 1].time_offset, 0.1 * (kColsO - 1) / kColsO, 1e-8);  // float seconds
  EXPECT_EQ(h.warnings().total(), 0);
  EXPECT_EQ(s.source->frame_count(), std::optional<std::size_t>(kScansO));
}

TEST(BzipBag, TheDriveReadsTheSameWhenCompressed) {
  TempDir dir;
  write_drive_bag(dir.file("plain.bag"));
  write_drive_bag(dir.file("bz2.bag"), rosbag::compression::BZ2);
  lvio::test::SourceHarness h1, h2;
  LoadedSource s1, s2;
  const Output a = run(h1, s1, drive_config(dir.file("plain.bag")));
  const Output b = run(h2, s2, drive_config(dir.file("bz2.bag")));
  ASSERT_EQ(a.all.size(), b.all.size());
  for (std::size_t i = 0; i < a.all.size(); ++i) {
    ASSERT_EQ(a.all[i]->stamp, b.all[i]->stamp);
    ASSERT_EQ(a.all[i]->channel, b.all[i]->channel);
  }
  EXPECT_EQ(h1.warnings().total(), h2.warnings().total());
}

}  // namespace
}  // namespace lvio::ros1::test
