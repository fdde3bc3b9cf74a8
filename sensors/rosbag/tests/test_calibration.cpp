// Calibration and timing parameters: what the config may say and the one-line errors when it is wrong.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "lvio/host/config.hpp"
#include "lvio/ros1/calibration_params.hpp"

namespace lvio::ros1 {
namespace {

Params params(const std::string& yaml) {
  const ConfigNode node = parse_config_text(yaml, "bag.yaml");
  return resolve_params(&node, rosbag_spec().params, "sources.bag");
}

std::string config_error(const std::string& yaml) {
  try {
    const Params p = params(yaml);
    read_calibration(p, read_settings(p));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const std::string kStereo =
    "path: x.bag\nstereo_left_topic: /l\nstereo_right_topic: /r\n"
    "left_intrinsics: [400, 401, 320, 240]\n";

TEST(RosbagSettings, TimingParametersInTheirUnits) {
  const Params p = params("path: x.bag\nimu_topic: /imu\nstereo_tolerance: 0.004\nreorder_window: 0.25\n");
  const Settings s = read_settings(p);
  EXPECT_EQ(s.stereo_tolerance, 4'000'000);
  EXPECT_EQ(s.reorder_window, 250'000'000);
  EXPECT_TRUE(s.use_header_stamp);
  EXPECT_FALSE(s.stereo());
  EXPECT_EQ(s.gnss_default_sigma, 5.0);
  const Settings d = read_settings(params("path: x.bag\nimu_topic: /imu\n"));
  EXPECT_EQ(d.stereo_tolerance, 3'000'000);
  EXPECT_EQ(d.reorder_window, 500'000'000);
}

TEST(RosbagSettings, TopicMistakesAreOneLineErrors) {
  EXPECT_NE(config_error("path: x.bag\n").find("no topic to read"), std::string::npos);
  EXPECT_NE(config_error("path: x.bag\nstereo_left_topic: /l\nleft_intrinsics: [1, 1, 0, 0]\n")
                .find("bag.yaml:2: sources.bag.stereo_left_topic: stereo needs both"),
            std::string::npos);
  EXPECT_NE(config_error("path: x.bag\nimu_topic: /a\nlidar_topic: /a\n")
                .find("sources.bag.lidar_topic: topic '/a' is also the imu_topic"),
            std::string::npos);
  EXPECT_NE(config_error("imu_topic: /a\n").find("path: missing required parameter"), std::string::npos);
  EXPECT_NE(config_error("path: x.bag\nimu_topic: /a\nstereo_tolerance: -1\n").find("stereo_tolerance"),
            std::string::npos);
}

TEST(RosbagCalibration, StereoNeedsIntrinsicsAndABaseline) {
  EXPECT_NE(config_error("path: x.bag\nstereo_left_topic: /l\nstereo_right_topic: /r\n"
                         "T_left_right: [1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n")
                .find("left_intrinsics: expected [fx, fy, cx, cy] in px with fx, fy > 0 (required with stereo"),
            std::string::npos);
  EXPECT_NE(config_error(kStereo).find("T_left_right: required with stereo topics"), std::string::npos);
  EXPECT_NE(config_error(kStereo + "T_left_right: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n")
                .find("baseline is zero"),
            std::string::npos);
  EXPECT_NE(config_error(kStereo + "T_left_right: [1, 0, 0]\n")
                .find("bag.yaml:5: sources.bag.T_left_right: "
                      "expected 16 numbers"),
            std::string::npos);
  EXPECT_NE(config_error(kStereo + "T_left_right: [2, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n")
                .find("not a rotation"),
            std::string::npos);
  EXPECT_NE(
      config_error(kStereo + "T_left_right: [1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1]\n").find("last row"),
      std::string::npos);
  EXPECT_NE(
      config_error(kStereo + "T_left_right: [1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1]\n").find("determinant"),
      std::string::npos);  // a reflection
  EXPECT_NE(config_error(kStereo + "T_left_right: [1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
                                   "left_distortion: [0.1, 0.2]\n")
                .find("left_distortion: expected [k1, k2, p1, p2]"),
            std::string::npos);
}

TEST(RosbagCalibration, ARectifiedPairSharesTheLeftIntrinsics) {
  const Params p =
      params(kStereo + "T_left_right: [1, 0, 0, 0.12, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n" + "body_frame: left\n");
  Calibration c = read_calibration(p, read_settings(p));
  EXPECT_EQ(c.body_frame, "left");
  ASSERT_EQ(c.channels.size(), 1u);
  const auto& st = c.channels.at("stereo");
  ASSERT_EQ(st.cameras.size(), 2u);
  EXPECT_EQ(st.cameras[1].fx, 400);
  EXPECT_EQ(st.cameras[1].fy, 401);
  EXPECT_FALSE(st.cameras[0].distorted);
  EXPECT_TRUE(st.rectified);
  EXPECT_TRUE(st.T_body_sensor.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_DOUBLE_EQ(st.values.at("baseline_m"), 0.12);
  add_bag_facts(c, BagFacts{640, 480, 640, 480, 20.0, 0, 0, 100});
  EXPECT_EQ(c.channels.at("stereo").values.at("rate_hz"), 20.0);
  EXPECT_EQ(c.channels.at("stereo").cameras[1].width, 640);
  EXPECT_EQ(c.channels.at("stereo").cameras[0].height, 480);
}

TEST(RosbagCalibration, PosesAreProjectedOntoRotations) {
  // A rotation about z by 30 degrees printed to 7 digits, as calibration files do.
  const std::vector<double> v = {0.8660254, -0.5, 0, 1, 0.5, 0.8660254, 0, 2, 0, 0, 1, 3, 0, 0, 0, 1};
  const Eigen::Isometry3d T = parse_pose(v, "here");
  EXPECT_NEAR((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-15);
  EXPECT_NEAR(T.linear()(0, 1), -0.5, 1e-7);
  EXPECT_EQ(T.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(parse_pose({}, "here").isApprox(Eigen::Isometry3d::Identity()));
}

TEST(RosbagCalibration, ImuNoiseAndTheRateFromTheBag) {
  const Params p = params(
      "path: x.bag\nimu_topic: /imu\nimu_noise: [0.01, 0.001, 0.0002, 0.00003]\n"
      "T_body_imu: [0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1]\n");
  Calibration c = read_calibration(p, read_settings(p));
  add_bag_facts(c, BagFacts{0, 0, 0, 0, 0, 199.5, 0, std::nullopt});
  const auto& imu = c.channels.at("imu");
  ASSERT_TRUE(imu.imu);
  EXPECT_EQ(imu.imu->accel_noise_density, 0.01);
  EXPECT_EQ(imu.imu->accel_random_walk, 0.0002);
  EXPECT_EQ(imu.imu->rate_hz, 199.5);
  EXPECT_NEAR(imu.T_body_sensor.linear()(1, 0), 1.0, 1e-12);
  EXPECT_EQ(imu.T_body_sensor.translation().z(), 0.5);
  EXPECT_NE(config_error("path: x.bag\nimu_topic: /imu\nimu_noise: [0.01, -1, 0, 0]\n").find("each >= 0"),
            std::string::npos);
}

// The ```yaml blocks of the README, each a `sources: rosbag:` section.
std::vector<std::string> readme_examples() {
  std::ifstream in(std::string(LVIO_SOURCE_DIR) + "/sensors/rosbag/README.md");
  std::stringstream text;
  text << in.rdbuf();
  std::vector<std::string> blocks;
  const std::string s = text.str(), open = "```yaml\n", close = "```";
  for (auto at = s.find(open); at != std::string::npos; at = s.find(open, at)) {
    const auto begin = at + open.size(), end = s.find(close, begin);
    blocks.push_back(s.substr(begin, end - begin));
    at = end;
  }
  return blocks;
}

TEST(RosbagReadme, TheConfigExamplesAreValid) {
  const auto blocks = readme_examples();
  ASSERT_EQ(blocks.size(), 2u);
  std::vector<Calibration> cals;
  for (const auto& yaml : blocks) {
    const ConfigNode root = parse_config_text(yaml, "README.md");
    const ConfigNode* node = root.find("sources") ? root.find("sources")->find("rosbag") : nullptr;
    ASSERT_NE(node, nullptr) << yaml;
    const Params p = resolve_params(node, rosbag_spec().params, "sources.rosbag", {"source", "channels"});
    cals.push_back(read_calibration(p, read_settings(p)));
  }
  // EuRoC: the stereo baseline of MH_01's sensor.yaml, 11.0 cm.
  EXPECT_NEAR(cals[0].channels.at("stereo").values.at("baseline_m"), 0.110078, 1e-6);
  EXPECT_TRUE(cals[0].channels.at("stereo").cameras[1].distorted);
  EXPECT_EQ(cals[0].channels.at("imu").imu->gyro_noise_density, 1.6968e-04);
  // LIO-SAM style: lidar, IMU and GNSS, no stereo.
  EXPECT_EQ(cals[1].channels.count("stereo"), 0u);
  EXPECT_EQ(cals[1].channels.at("lidar").T_body_sensor.linear()(2, 2), -1.0);
  EXPECT_EQ(cals[1].channels.at("gnss").T_body_sensor.translation().z(), 0.4);
}

}  // namespace
}  // namespace lvio::ros1
