#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "lvio/trajectory_io.hpp"

namespace {
namespace fs = std::filesystem;
using namespace lvio;

class TrajectoryFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("lvio_traj_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    for (int i = 0; i < 5; ++i) {
      StampedPose p;
      p.stamp = 1317384506123456789LL + i * 103456789LL;
      p.pose.linear() = Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
      p.pose.translation() = Eigen::Vector3d(i * 1.5, -i, 0.25 * i);
      poses_.push_back(p);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  void expect_same(const std::vector<StampedPose>& got, bool stamps = true) const {
    ASSERT_EQ(got.size(), poses_.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      if (stamps) {
        EXPECT_EQ(got[i].stamp, poses_[i].stamp);
      }
      EXPECT_LT((got[i].pose.matrix() - poses_[i].pose.matrix()).norm(), 1e-8);
    }
  }
  fs::path dir_;
  std::vector<StampedPose> poses_;
};

TEST_F(TrajectoryFiles, AllThreeFormatsRoundTripWithExactStamps) {
  write_tum(path("t.tum"), poses_);
  write_kitti(path("t.kitti"), poses_);
  write_euroc(path("t.csv"), poses_);
  expect_same(read_tum(path("t.tum")));
  expect_same(read_euroc(path("t.csv")));
  std::vector<Timestamp> stamps;
  for (const auto& p : poses_) stamps.push_back(p.stamp);
  expect_same(read_kitti(path("t.kitti"), stamps));
  expect_same(read_trajectory(path("t.tum")));
  expect_same(read_trajectory(path("t.csv")));
  const auto by_index = read_trajectory(path("t.kitti"));
  expect_same(by_index, false);
  EXPECT_EQ(by_index[3].stamp, 3'000'000'000LL);
}

TEST(StampParsing, IsExactToTheNanosecond) {
  Timestamp t = 0;
  ASSERT_TRUE(parse_stamp("1317384506.123456789", t));
  EXPECT_EQ(t, 1317384506123456789LL);
  ASSERT_TRUE(parse_stamp("0.5", t));
  EXPECT_EQ(t, 500000000LL);
  ASSERT_TRUE(parse_stamp("1.000000e+01", t));
  EXPECT_EQ(t, 10'000'000'000LL);
  EXPECT_FALSE(parse_stamp("12:30", t));
  // Found by fuzz_trajectory: beyond 64-bit nanoseconds the conversion was undefined.
  EXPECT_FALSE(parse_stamp("5.1843e+30", t));
  EXPECT_FALSE(parse_stamp("9999999999.5", t));
  EXPECT_FALSE(parse_stamp("-9.3e9", t));
  ASSERT_TRUE(parse_stamp("9100000000.25", t));
  EXPECT_EQ(t, 9'100'000'000'250'000'000LL);
  EXPECT_FALSE(parse_stamp("", t));
  EXPECT_EQ(format_stamp(1317384506000000001LL), "1317384506.000000001");
}

TEST_F(TrajectoryFiles, MalformedFilesNameFileAndLine) {
  auto error = [](const std::function<void()>& fn) {
    try {
      fn();
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const auto short_line = write("a.tum", "# header\n1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n");
  EXPECT_EQ(error([&] { read_tum(short_line); }),
            short_line + ":3: TUM line needs 8 values (t x y z qx qy qz qw), got 7");
  const auto bad_number = write("b.tum", "1.0 0 x 0 0 0 0 1\n");
  EXPECT_EQ(error([&] { read_tum(bad_number); }), bad_number + ":1: expected a number, got 'x'");
  const auto bad_quat = write("c.tum", "1.0 0 0 0 0 0 0 2\n");
  EXPECT_NE(error([&] { read_tum(bad_quat); }).find(":1: quaternion is not unit length"), std::string::npos);
  const auto kitti = write("d.kitti", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(error([&] { read_kitti(kitti, {1, 2}); }).find("1 poses but 2 time stamps"), std::string::npos);
  const auto not_rot = write("e.kitti", "2 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(error([&] { read_kitti(not_rot); }).find(":1: not a rotation matrix"), std::string::npos);
  EXPECT_NE(error([&] { read_trajectory(write("f.txt", "1 2 3\n")); }).find("unknown trajectory format: 3 columns"),
            std::string::npos);
  EXPECT_NE(error([&] { read_tum("/nonexistent.tum"); }).find("/nonexistent.tum: cannot open"), std::string::npos);
}

}  // namespace
