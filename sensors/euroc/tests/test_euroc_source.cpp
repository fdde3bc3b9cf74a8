// The euroc source on small fake sequences: merge order, limits, pairing, frames, and how it reports bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fake_mav0.hpp"
#include "lvio/euroc/euroc_source.hpp"
#include "lvio/host/plugin_loader.hpp"
#include "lvio/sensors/dataset_files.hpp"
#include "lvio_test/source_harness.hpp"

namespace lvio::euroc {
namespace {
namespace fs = std::filesystem;
using lvio::test::SourceHarness;
using test::FakeMav0;
using test::kFirstStamp;
using test::TempDir;

std::string config(const std::string& path, const std::string& extra = "") {
  return "{path: '" + path + "'" + (extra.empty() ? "" : ", " + extra) + "}";
}

std::vector<MeasurementPtr> play(const std::string& path, SourceHarness& harness, EurocSource& source,
                                 const std::string& extra = "") {
  harness.configure(source, EurocSource::spec(), config(path, extra));
  return SourceHarness::drain(source);
}

std::string configure_error(const std::string& path) {
  EurocSource source;
  SourceHarness harness;
  try {
    harness.configure(source, EurocSource::spec(), config(path));
  } catch (const sensors::DatasetError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "configure did not fail";
  return {};
}

int count(const std::vector<MeasurementPtr>& ms, const std::string& channel) {
  return static_cast<int>(std::count_if(ms.begin(), ms.end(), [&](const auto& m) { return m->channel == channel; }));
}

TEST(EurocSource, MergesImuAndStereoByStamp) {
  TempDir dir;
  test::write_fake_mav0(dir.path(), FakeMav0{});
  EurocSource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), harness, source);
  ASSERT_EQ(ms.size(), 84u);
  EXPECT_EQ(count(ms, "stereo"), 4);
  EXPECT_EQ(count(ms, "imu"), 80);
  EXPECT_EQ(source.frame_count(), 4u);
  EXPECT_EQ(ms.front()->stamp, kFirstStamp - 10000000);
  for (std::size_t i = 1; i < ms.size(); ++i) {
    ASSERT_LE(ms[i - 1]->stamp, ms[i]->stamp) << i;
    if (ms[i - 1]->stamp == ms[i]->stamp) {
      EXPECT_EQ(ms[i - 1]->channel, "imu") << "IMU first at equal stamps";
    }
  }
  int frame = 0;
  for (const auto& m : ms) {
    EXPECT_EQ(validate_measurement(*m), "");
    if (m->channel == "imu") {
      const auto& s = std::get<ImuSample>(m->payload);
      EXPECT_EQ(s.gyro.x(), 0.01);
      EXPECT_EQ(s.accel, Eigen::Vector3d(9.0874956666666655, 0.13075533333333333, -3.6938381666666662));
      continue;
    }
    EXPECT_EQ(m->stamp, kFirstStamp + frame * 50000000LL);
    const auto& pair = std::get<StereoImages>(m->payload);
    EXPECT_EQ(pair.left.width, 40);
    EXPECT_EQ(pair.left.height, 30);
    EXPECT_EQ(pair.left.pixels[5], frame + 5);
    EXPECT_EQ(pair.right.pixels[5], 100 + frame + 5);
    ++frame;
  }
  EXPECT_EQ(harness.warnings().total(), 0);
  const auto gt = source.ground_truth();
  ASSERT_EQ(gt.size(), 4u);
  EXPECT_EQ(gt[3].stamp, kFirstStamp + 150000000);
  EXPECT_NEAR(gt[3].pose.translation().x(), 0.3, 1e-12);
}

TEST(EurocSource, MaxFramesEndsImuAndGroundTruthAtTheLastPair) {
  TempDir dir;
  test::write_fake_mav0(dir.path(), FakeMav0{});
  EurocSource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), harness, source, "max_frames: 2");
  EXPECT_EQ(count(ms, "stereo"), 2);
  EXPECT_EQ(count(ms, "imu"), 13);  // t0 - 10 ms .. t0 + 50 ms at 5 ms
  EXPECT_EQ(ms.back()->channel, "stereo");
  EXPECT_EQ(ms.back()->stamp, kFirstStamp + 50000000);
  EXPECT_EQ(source.ground_truth().size(), 2u);
}

TEST(EurocSource, CalibrationFromSensorYaml) {
  TempDir dir;
  test::write_fake_mav0(dir.path(), FakeMav0{});
  EurocSource source;
  SourceHarness harness;
  harness.configure(source, EurocSource::spec(), config(dir.path()));
  const Calibration c = source.calibration();
  EXPECT_EQ(c.body_frame, "imu");
  const ChannelCalibration& st = c.channels.at("stereo");
  EXPECT_FALSE(st.rectified);
  ASSERT_EQ(st.cameras.size(), 2u);
  EXPECT_EQ(st.cameras[0].width, 40);
  EXPECT_DOUBLE_EQ(st.cameras[0].fx, 458.654);
  EXPECT_DOUBLE_EQ(st.cameras[1].cx, 379.999);
  EXPECT_TRUE(st.cameras[1].distorted);
  EXPECT_DOUBLE_EQ(st.cameras[1].radtan[0], -0.28368365);
  EXPECT_EQ(st.T_body_sensor.translation(), Eigen::Vector3d(-0.0216401454975, -0.064676986768, 0.00981073058949));
  // The right camera ~0.11 m along the left camera's +x.
  EXPECT_NEAR(st.T_left_right.translation().x(), 0.1100, 5e-4);
  EXPECT_NEAR(st.values.at("baseline_m"), 0.110078, 1e-5);
  EXPECT_DOUBLE_EQ(st.values.at("rate_hz"), 20);
  const ChannelCalibration& imu = c.channels.at("imu");
  EXPECT_TRUE(imu.T_body_sensor.isApprox(Eigen::Isometry3d::Identity()));
  ASSERT_TRUE(imu.imu.has_value());
  EXPECT_DOUBLE_EQ(imu.imu->gyro_noise_density, 1.6968e-04);
  EXPECT_DOUBLE_EQ(imu.imu->accel_random_walk, 3.0e-3);
  EXPECT_DOUBLE_EQ(imu.imu->rate_hz, 200);
}

// Kalibr's body frame B need not be the IMU; everything is re-expressed in imu0, the body frame.
TEST(EurocSource, BodyIsTheImuEvenWhenItsTbsIsNotIdentity) {
  TempDir dir;
  const std::string mav0 = test::write_fake_mav0(dir.path(), FakeMav0{});
  test::write_text(mav0 + "/imu0/sensor.yaml",
                   test::replaced(test::imu0_yaml(), "[1.0, 0.0, 0.0, 0.0,", "[1.0, 0.0, 0.0, 0.5,"));
  EurocSource source;
  SourceHarness harness;
  harness.configure(source, EurocSource::spec(), config(dir.path()));
  const Calibration c = source.calibration();
  EXPECT_TRUE(c.channels.at("imu").T_body_sensor.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_NEAR(c.channels.at("stereo").T_body_sensor.translation().x(), -0.0216401454975 - 0.5, 1e-12);
  // Ground truth is the pose of B (the estimate's T_BS is identity); the IMU sits 0.5 m along B's x.
  const Eigen::Quaterniond q_world_B(0.069433, -0.824237, -0.106942, -0.551702);
  const Eigen::Vector3d p_world_imu =
      Eigen::Vector3d(0.0, 2.1834, 0.948427) + q_world_B.normalized() * Eigen::Vector3d(0.5, 0, 0);
  EXPECT_TRUE(source.ground_truth()[0].pose.translation().isApprox(p_world_imu, 1e-9));
}

TEST(EurocSource, PairingTolerance) {
  TempDir dir;
  FakeMav0 fake;
  fake.right_offset = 2000000;  // cam1 2 ms late
  test::write_fake_mav0(dir.path(), fake);
  {
    EurocSource source;
    SourceHarness harness;
    const auto ms = play(dir.path(), harness, source);
    EXPECT_EQ(count(ms, "stereo"), 4);
    EXPECT_EQ(harness.warnings().total(), 0);
  }
  EurocSource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), harness, source, "stereo_tolerance: 0.001");
  EXPECT_EQ(count(ms, "stereo"), 0);
  EXPECT_EQ(count(ms, "imu"), 80);
  EXPECT_EQ(source.calibration().channels.count("stereo"), 0u);
  const auto w = harness.warnings().entries();
  EXPECT_NE(w.at("source.stereo_pairing").first_message.find("4 cam0 and 4 cam1 images have no partner within 0.001 s"),
            std::string::npos);
  EXPECT_NE(w.at("source.stream").first_message.find("no stereo pairs"), std::string::npos);
}

TEST(EurocSource, PathMayBeMav0Itself) {
  TempDir dir;
  const std::string mav0 = test::write_fake_mav0(dir.path(), FakeMav0{});
  for (const std::string& path : {mav0, mav0 + "/"}) {
    EurocSource source;
    SourceHarness harness;
    EXPECT_EQ(play(path, harness, source).size(), 84u) << path;
  }
  fs::remove(mav0 + "/cam0/data/" + std::to_string(kFirstStamp) + ".png");
  EurocSource source;
  SourceHarness harness;
  play(mav0 + "//", harness, source);
  EXPECT_EQ(harness.warnings().entries().at("source.image").first_message,
            "source: " + mav0 + "/cam0/data/" + std::to_string(kFirstStamp) +
                ".png: image file not found; stereo pair skipped");
}

TEST(EurocSource, MissingMav0NamesThePath) {
  TempDir dir;
  EXPECT_EQ(configure_error(dir.path()),
            dir.path() + ": no mav0 folder (expected PATH/mav0/{cam0,cam1,imu0} or PATH = the mav0 folder)");
  EXPECT_EQ(configure_error(dir.path() + "/absent"), dir.path() + "/absent: EuRoC dataset folder not found");
  fs::create_directories(dir.path() + "/mav0");
  EXPECT_EQ(configure_error(dir.path()), dir.path() + "/mav0: neither cam0/cam1 nor imu0");
  const std::string mav0 = test::write_fake_mav0(dir.path(), FakeMav0{});
  fs::remove_all(mav0 + "/cam1");
  test::write_text(mav0 + "/imu0/data.csv", "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n");
  EXPECT_EQ(configure_error(dir.path()), mav0 + ": no stereo pairs and no IMU samples to play");
}

TEST(EurocSource, MalformedSensorYamlNamesFileAndField) {
  TempDir dir;
  const std::string mav0 = test::write_fake_mav0(dir.path(), FakeMav0{});
  test::write_text(mav0 + "/cam1/sensor.yaml", test::replaced(test::cam1_yaml(40, 30), "distortion_coefficients: [",
                                                              "distortion_coefficients: [1, "));
  EXPECT_EQ(configure_error(dir.path()),
            mav0 + "/cam1/sensor.yaml: distortion_coefficients: expected a list of 4 numbers, got 5 values");
  test::write_text(mav0 + "/cam1/sensor.yaml", test::cam1_yaml(41, 30));
  EXPECT_EQ(configure_error(dir.path()), mav0 + "/cam1/sensor.yaml: resolution: differs from cam0's");
  fs::remove(mav0 + "/imu0/sensor.yaml");
  EXPECT_EQ(configure_error(dir.path()), mav0 + "/imu0/sensor.yaml: sensor.yaml not found");
}

TEST(EurocSource, NanImuRowIsSkippedWithAWarning) {
  TempDir dir;
  const std::string mav0 = test::write_fake_mav0(dir.path(), FakeMav0{});
  const std::string csv = mav0 + "/imu0/data.csv";
  test::write_text(csv, test::replaced(test::read_text(csv), ",9.0874956666666655,", ",nan,"));
  EurocSource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), harness, source);
  EXPECT_EQ(count(ms, "imu"), 79);
  EXPECT_EQ(ms.front()->stamp, kFirstStamp - 5000000);  // the first row was the bad one
  const auto w = harness.warnings().entries();
  ASSERT_EQ(w.count("source.csv"), 1u);
  EXPECT_EQ(w.at("source.csv").first_message, "source: " + csv + ": row 1 (" + std::to_string(kFirstStamp - 10000000) +
                                                  "): column 5: non-finite value 'nan'; row skipped");
  EXPECT_EQ(harness.diagnostics().counters().at("csv_rows_skipped"), 1);
}

TEST(EurocSource, MissingOrWrongSizedImageSkipsThePair) {
  TempDir dir;
  const std::string mav0 = test::write_fake_mav0(dir.path(), FakeMav0{});
  const std::string missing = mav0 + "/cam1/data/" + std::to_string(kFirstStamp + 50000000) + ".png";
  fs::remove(missing);
  const std::string wrong = mav0 + "/cam0/data/" + std::to_string(kFirstStamp + 100000000) + ".png";
  cv::imwrite(wrong, cv::Mat(30, 20, CV_8UC1, cv::Scalar(7)));
  EurocSource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), harness, source);
  EXPECT_EQ(count(ms, "stereo"), 2);
  EXPECT_EQ(count(ms, "imu"), 80);
  const auto w = harness.warnings().entries();
  EXPECT_EQ(w.at("source.image").count, 2);
  EXPECT_EQ(w.at("source.image").first_message, "source: " + missing + ": image file not found; stereo pair skipped");
  EXPECT_EQ(harness.diagnostics().counters().at("stereo_pairs_skipped"), 2);
}

TEST(EurocSource, JpegContentUnderAPngNameIsDecoded) {
  TempDir dir;
  const std::string mav0 = test::write_fake_mav0(dir.path(), FakeMav0{});
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", cv::Mat(30, 40, CV_8UC1, cv::Scalar(200)), jpeg);
  const std::string path = mav0 + "/cam0/data/" + std::to_string(kFirstStamp) + ".png";
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size()));
  EurocSource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), harness, source);
  EXPECT_EQ(count(ms, "stereo"), 4);
  for (const auto& m : ms)
    if (m->channel == "stereo") {
      EXPECT_NEAR(std::get<StereoImages>(m->payload).left.pixels[0], 200, 2);
      break;
    }
}

TEST(EurocSource, WithoutImu0OnlyStereo) {
  TempDir dir;
  const std::string mav0 = test::write_fake_mav0(dir.path(), FakeMav0{});
  fs::remove_all(mav0 + "/imu0");
  EurocSource source;
  SourceHarness harness;
  const auto ms = play(dir.path(), harness, source);
  EXPECT_EQ(ms.size(), 4u);
  EXPECT_EQ(count(ms, "stereo"), 4);
  EXPECT_EQ(source.calibration().channels.count("imu"), 0u);
  EXPECT_EQ(harness.warnings().entries().at("source.stream").first_message,
            "source: " + mav0 + "/imu0 not found: no imu stream");
}

TEST(EurocSource, PluginLoadsByNameAndPlays) {
  TempDir dir;
  test::write_fake_mav0(dir.path(), FakeMav0{});
  const PluginLoader loader({LVIO_PLUGIN_DIR});
  const auto lib = loader.load("euroc", PluginKind::Source);
  EXPECT_STREQ(lib->entry().name, "euroc");
  std::unique_ptr<Source> source(lib->entry().create_source());
  SourceHarness harness;
  harness.configure(*source, lib->spec(), config(dir.path(), "max_frames: 1"));
  EXPECT_EQ(SourceHarness::drain(*source).size(), 4u);  // IMU at t0 - 10, -5, 0 ms, then the pair at t0
  EXPECT_EQ(source->calibration().body_frame, "imu");
}

}  // namespace
}  // namespace lvio::euroc
