// The kitti_odometry source on small fake sequences: what it plays, its calibration and ground truth, and how it
// reports broken input.
#include <gtest/gtest.h>

#include <filesystem>

#include "fake_sequence.hpp"
#include "lvio/kitti_odometry/kitti_odometry_source.hpp"
#include "lvio/host/plugin_loader.hpp"
#include "lvio/sensors/dataset_files.hpp"
#include "lvio/trajectory_io.hpp"
#include "lvio_test/data.hpp"
#include "lvio_test/source_harness.hpp"

namespace lvio::kitti_odometry {
namespace {
namespace fs = std::filesystem;
using lvio::test::SourceHarness;
using test::FakeSequence;
using test::TempDir;

std::string config(const std::string& root, const std::string& extra = "") {
  return "{path: '" + root + "'" + (extra.empty() ? "" : ", " + extra) + "}";
}

std::vector<MeasurementPtr> play(const std::string& root, const std::string& extra, SourceHarness& harness,
                                 KittiOdometrySource& source) {
  harness.configure(source, KittiOdometrySource::spec(), config(root, extra));
  return SourceHarness::drain(source);
}

std::string configure_error(const std::string& yaml) {
  KittiOdometrySource source;
  SourceHarness harness;
  try {
    harness.configure(source, KittiOdometrySource::spec(), yaml);
  } catch (const std::exception& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "configure did not fail";
  return {};
}

std::string sequence_dir(const TempDir& d) { return d.path() + "/sequences/00"; }

TEST(KittiOdometrySource, PlaysStereoThenScanPerFrameAtTheTimesStamps) {
  TempDir dir;
  FakeSequence seq;
  seq.times = {"0.000000e+00", "1.037359e-01", "2.073381e-01", "3.110752e-01", "4.148039e-01"};
  test::write_fake_sequence(dir.path(), seq);
  KittiOdometrySource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), "", harness, source);
  EXPECT_EQ(source.frame_count(), 5u);
  ASSERT_EQ(ms.size(), 10u);
  const std::vector<Timestamp> stamps = {0, 103735900, 207338100, 311075200, 414803900};
  for (int i = 0; i < 5; ++i) {
    const auto& s = *ms[static_cast<std::size_t>(2 * i)];
    const auto& v = *ms[static_cast<std::size_t>(2 * i + 1)];
    EXPECT_EQ(s.channel, "stereo");
    EXPECT_EQ(v.channel, "velodyne");
    EXPECT_EQ(s.stamp, stamps[static_cast<std::size_t>(i)]);
    EXPECT_EQ(v.stamp, stamps[static_cast<std::size_t>(i)]);
    EXPECT_EQ(validate_measurement(s), "");
    EXPECT_EQ(validate_measurement(v), "");
    const auto& pair = std::get<StereoImages>(s.payload);
    EXPECT_EQ(pair.left.width, 64);
    EXPECT_EQ(pair.left.height, 24);
    EXPECT_EQ(pair.left.pixels[3], (i + 30) % 256);  // frame i, column 3
    EXPECT_EQ(pair.right.pixels[3], (128 + i + 30) % 256);
    const auto& cloud = std::get<PointCloud>(v.payload);
    EXPECT_EQ(cloud.points.size(), 64u * 200u);
    EXPECT_TRUE(cloud.has_ring);
    EXPECT_FALSE(cloud.has_time);
  }
  EXPECT_EQ(harness.warnings().total(), 0);
  EXPECT_TRUE(source.ground_truth().empty());  // no poses/00.txt
}

TEST(KittiOdometrySource, CalibrationIsSequence00s) {
  TempDir dir;
  test::write_fake_sequence(dir.path(), FakeSequence{});
  KittiOdometrySource source;
  SourceHarness harness;
  harness.configure(source, KittiOdometrySource::spec(), config(dir.path()));
  const Calibration c = source.calibration();
  EXPECT_EQ(c.body_frame, "cam0");
  ASSERT_EQ(c.channels.count("stereo"), 1u);
  const ChannelCalibration& st = c.channels.at("stereo");
  EXPECT_TRUE(st.T_body_sensor.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(st.rectified);
  ASSERT_EQ(st.cameras.size(), 2u);
  for (const auto& cam : st.cameras) {
    EXPECT_EQ(cam.width, 64);
    EXPECT_EQ(cam.height, 24);
    EXPECT_DOUBLE_EQ(cam.fx, 718.856);
    EXPECT_DOUBLE_EQ(cam.fy, 718.856);
    EXPECT_DOUBLE_EQ(cam.cx, 607.1928);
    EXPECT_DOUBLE_EQ(cam.cy, 185.2157);
    EXPECT_FALSE(cam.distorted);
  }
  const double baseline = 386.1448 / 718.856;  // -P1(0,3) / P1(0,0)
  EXPECT_NEAR(st.values.at("baseline_m"), baseline, 1e-12);
  EXPECT_NEAR(baseline, 0.5372, 1e-4);
  EXPECT_TRUE(st.T_left_right.linear().isIdentity());
  EXPECT_TRUE(st.T_left_right.translation().isApprox(Eigen::Vector3d(baseline, 0, 0)));

  ASSERT_EQ(c.channels.count("velodyne"), 1u);
  const Eigen::Isometry3d T = c.channels.at("velodyne").T_body_sensor;
  EXPECT_DOUBLE_EQ(T.translation().z(), -2.921968648686e-01);
  EXPECT_NEAR(T.linear()(1, 2), -9.999413164504e-01, 1e-6);
  EXPECT_NEAR(T.linear()(0, 0), 4.276802385584e-04, 1e-6);
}

TEST(KittiOdometrySource, GroundTruthIsTheRealPosesAtTheTimesStamps) {
  LVIO_REQUIRE_DATA("kitti_odometry/poses/00.txt");
  const std::string real = lvio::test::data_path("kitti_odometry");
  TempDir dir;
  FakeSequence seq;
  seq.frames = 6;
  seq.times = test::first_lines(real + "/sequences/00/times.txt", 6);
  seq.pose_lines = test::first_lines(real + "/poses/00.txt", 6);
  test::write_fake_sequence(dir.path(), seq);
  KittiOdometrySource source;
  SourceHarness harness;
  harness.configure(source, KittiOdometrySource::spec(), config(dir.path(), "start_frame: 2, max_frames: 3"));
  const auto gt = source.ground_truth();
  ASSERT_EQ(gt.size(), 3u);  // frames 2, 3, 4
  const auto all = read_kitti(real + "/poses/00.txt");
  const auto times = read_times(real + "/sequences/00/times.txt");
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(gt[i].stamp, times[i + 2]);
    EXPECT_TRUE(gt[i].pose.isApprox(all[i + 2].pose, 1e-12));
  }
  // Frame 4 of sequence 00, as printed in poses/00.txt: 3.43 m forward (+z of cam0).
  EXPECT_EQ(gt[2].pose.translation(), Eigen::Vector3d(-0.1874858, -0.1135202, 3.432648));
  const auto ms = SourceHarness::drain(source);
  ASSERT_EQ(ms.size(), 6u);
  EXPECT_EQ(ms.front()->stamp, times[2]);
  EXPECT_EQ(ms.back()->stamp, times[4]);
}

TEST(KittiOdometrySource, StartFrameBeyondTheSequenceIsAConfigError) {
  TempDir dir;
  test::write_fake_sequence(dir.path(), FakeSequence{});
  const std::string msg = configure_error(config(dir.path(), "start_frame: 5"));
  EXPECT_NE(msg.find("start_frame: sequence 00 has only 5 frames"), std::string::npos) << msg;
}

TEST(KittiOdometrySource, MissingVelodyneFolderLeavesOnlyStereo) {
  TempDir dir;
  FakeSequence seq;
  seq.velodyne = false;
  test::write_fake_sequence(dir.path(), seq);
  KittiOdometrySource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), "", harness, source);
  ASSERT_EQ(ms.size(), 5u);
  for (const auto& m : ms) EXPECT_EQ(m->channel, "stereo");
  EXPECT_EQ(source.calibration().channels.count("velodyne"), 0u);
  const auto entries = harness.warnings().entries();
  ASSERT_EQ(harness.warnings().total(), 1);
  EXPECT_NE(entries.at("source.stream").first_message.find(sequence_dir(dir) + "/velodyne has no scans"),
            std::string::npos);
}

TEST(KittiOdometrySource, MissingImagesLeaveOnlyVelodyneAndNoTrIsThenAnError) {
  TempDir dir;
  test::write_fake_sequence(dir.path(), FakeSequence{});
  fs::remove_all(sequence_dir(dir) + "/image_1");
  KittiOdometrySource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), "", harness, source);
  ASSERT_EQ(ms.size(), 5u);
  for (const auto& m : ms) EXPECT_EQ(m->channel, "velodyne");
  EXPECT_EQ(harness.warnings().total(), 1);

  const std::string calib = test::kKitti00Calib;
  test::write_text(sequence_dir(dir) + "/calib.txt", calib.substr(0, calib.find("Tr:")));
  const std::string msg = configure_error(config(dir.path()));
  EXPECT_EQ(msg, sequence_dir(dir) + "/calib.txt: Tr: missing (the Velodyne-to-cam0 transform)");
}

TEST(KittiOdometrySource, MissingSequenceOrDatasetNamesTheFolder) {
  TempDir dir;
  test::write_fake_sequence(dir.path(), FakeSequence{});
  EXPECT_EQ(configure_error(config(dir.path(), "sequence: '07'")), dir.path() + "/sequences/07: sequence 07 not found");
  EXPECT_EQ(configure_error(config(dir.path() + "/nowhere")),
            dir.path() + "/nowhere: KITTI odometry dataset folder not found");
  EXPECT_NE(configure_error("{}").find("path: missing required parameter"), std::string::npos);
}

TEST(KittiOdometrySource, BadCalibOrTimesLineNamesTheFile) {
  TempDir dir;
  FakeSequence seq;
  std::string calib = test::kKitti00Calib;
  calib.replace(calib.find("-3.861448000000e+02"), 19, "-3.86x448000000e+02");
  seq.calib = calib;
  test::write_fake_sequence(dir.path(), seq);
  EXPECT_EQ(configure_error(config(dir.path())),
            sequence_dir(dir) + "/calib.txt: P1: expected a number, got '-3.86x448000000e+02'");

  test::write_text(sequence_dir(dir) + "/calib.txt", test::kKitti00Calib);
  test::write_text(sequence_dir(dir) + "/times.txt", "0.0\n0.1\n0.1\n0.3\n0.4\n");
  EXPECT_EQ(configure_error(config(dir.path())),
            sequence_dir(dir) +
                "/times.txt: frame 2: time 0.100000000 s is not after the previous frame's "
                "0.100000000 s");
  test::write_text(sequence_dir(dir) + "/times.txt", "0.0\n0.1\nabc\n");
  EXPECT_NE(configure_error(config(dir.path())).find(sequence_dir(dir) + "/times.txt:3:"), std::string::npos);
  fs::remove(sequence_dir(dir) + "/times.txt");
  EXPECT_EQ(configure_error(config(dir.path())),
            sequence_dir(dir) + "/times.txt: frame times file times.txt not found");
}

TEST(KittiOdometrySource, PosesCountMismatchIsAnError) {
  TempDir dir;
  FakeSequence seq;
  seq.pose_lines = {"1 0 0 0 0 1 0 0 0 0 1 0", "1 0 0 0 0 1 0 0 0 0 1 1"};
  test::write_fake_sequence(dir.path(), seq);
  EXPECT_EQ(configure_error(config(dir.path())), dir.path() + "/poses/00.txt: 2 poses but 5 time stamps");
}

TEST(KittiOdometrySource, CorruptImageSkipsThatStereoFrameWithAWarning) {
  TempDir dir;
  test::write_fake_sequence(dir.path(), FakeSequence{});
  test::write_text(sequence_dir(dir) + "/image_1/000002.png", "\x89PNG\r\n not really");
  fs::remove(sequence_dir(dir) + "/image_0/000003.png");
  KittiOdometrySource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), "", harness, source);
  int stereo = 0, velodyne = 0;
  for (const auto& m : ms) (m->channel == "stereo" ? stereo : velodyne)++;
  EXPECT_EQ(stereo, 3);
  EXPECT_EQ(velodyne, 5);
  const auto entries = harness.warnings().entries();
  ASSERT_EQ(entries.count("source.image"), 1u);
  EXPECT_EQ(entries.at("source.image").count, 2);
  EXPECT_EQ(entries.at("source.image").first_message,
            "source: " + sequence_dir(dir) + "/image_1/000002.png: corrupt or unsupported image; frame skipped");
  EXPECT_EQ(harness.diagnostics().counters().at("stereo_frames_skipped"), 2);
}

TEST(KittiOdometrySource, ImageOfAnotherSizeIsSkipped) {
  TempDir dir;
  test::write_fake_sequence(dir.path(), FakeSequence{});
  FakeSequence big;
  big.frames = 2;
  big.width = 32;
  TempDir other;
  test::write_fake_sequence(other.path(), big);
  fs::copy_file(other.path() + "/sequences/00/image_0/000001.png", sequence_dir(dir) + "/image_0/000001.png",
                fs::copy_options::overwrite_existing);
  KittiOdometrySource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), "", harness, source);
  EXPECT_EQ(ms.size(), 9u);
  EXPECT_NE(harness.warnings()
                .entries()
                .at("source.image")
                .first_message.find("image_0/000001.png: 32x24 pixels, the sequence's are 64x24"),
            std::string::npos);
}

TEST(KittiOdometrySource, TruncatedScanIsSkippedWithAWarning) {
  TempDir dir;
  test::write_fake_sequence(dir.path(), FakeSequence{});
  const std::string bin = sequence_dir(dir) + "/velodyne/000001.bin";
  fs::resize_file(bin, fs::file_size(bin) - 3);
  KittiOdometrySource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), "", harness, source);
  EXPECT_EQ(ms.size(), 9u);
  const auto entries = harness.warnings().entries();
  ASSERT_EQ(entries.count("source.velodyne"), 1u);
  EXPECT_EQ(entries.at("source.velodyne").first_message.rfind("source: " + bin + ": truncated Velodyne scan", 0), 0u);
}

TEST(KittiOdometrySource, PluginLoadsByNameAndPlays) {
  TempDir dir;
  test::write_fake_sequence(dir.path(), FakeSequence{});
  const PluginLoader loader({LVIO_PLUGIN_DIR});
  const auto lib = loader.load("kitti_odometry", PluginKind::Source);
  EXPECT_STREQ(lib->entry().name, "kitti_odometry");
  std::unique_ptr<Source> source(lib->entry().create_source());
  SourceHarness harness;
  harness.configure(*source, lib->spec(), config(dir.path(), "max_frames: 2"));
  EXPECT_EQ(SourceHarness::drain(*source).size(), 4u);
  EXPECT_EQ(source->calibration().body_frame, "cam0");
}

}  // namespace
}  // namespace lvio::kitti_odometry
