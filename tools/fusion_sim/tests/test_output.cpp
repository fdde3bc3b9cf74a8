// The written drive: KITTI raw formats, counts and stamps, drops, determinism, the command line.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "lvio/kitti_raw/kitti_raw_source.hpp"
#include "lvio/trajectory_io.hpp"
#include "lvio_test/process.hpp"
#include "lvio_test/source_harness.hpp"
#include "oxts.hpp"
#include "sim_fixture.hpp"

namespace lvio::sim {
namespace {

namespace fs = std::filesystem;

std::vector<double> values(const std::string& line, const std::string& key) {
  EXPECT_EQ(line.rfind(key + ":", 0), 0u) << line;
  std::istringstream in(line.substr(key.size() + 1));
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

std::map<std::string, std::vector<double>> calib(const std::string& path) {
  std::map<std::string, std::vector<double>> out;
  for (const std::string& l : test::read_lines(path)) {
    const auto c = l.find(':');
    EXPECT_NE(c, std::string::npos) << l;
    const std::string key = l.substr(0, c);
    if (key == "calib_time") continue;
    out[key] = values(l, key);
  }
  return out;
}

std::vector<float> read_bin(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes.size() % 16, 0u) << path;
  std::vector<float> v(bytes.size() / 4);
  std::memcpy(v.data(), bytes.data(), v.size() * 4);
  return v;
}

void expect_increasing(const std::vector<Timestamp>& s, Timestamp step, const std::string& what) {
  for (std::size_t i = 1; i < s.size(); ++i) {
    EXPECT_GT(s[i], s[i - 1]) << what << " line " << i;
    if (step > 0) {
      EXPECT_EQ(s[i] - s[i - 1], step) << what << " line " << i;
    }
  }
}

std::size_t files_in(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

TEST(Output, EveryStreamParsesInTheKittiRawFormats) {
  const test::RunResult& run = test::loop_run();
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string d = test::drive_dir(run.dir);
  // Cameras: 30 grey PNGs each, stamps 100 ms apart.
  for (const char* cam : {"image_00", "image_01"}) {
    const auto s = test::read_kitti_stamps(d + "/" + cam + "/timestamps.txt");
    ASSERT_EQ(s.size(), 30u);
    expect_increasing(s, 100000000, cam);
    EXPECT_EQ(files_in(d + "/" + cam + "/data"), 30u);
  }
  const auto cam_stamps = test::read_kitti_stamps(d + "/image_00/timestamps.txt");
  EXPECT_EQ(test::read_lines(d + "/image_00/timestamps.txt").front(), "2011-09-26 12:00:00.000000000");
  // Lidar: the sweep brackets the forward-facing stamp, sweeps abut, and the camera fires at the forward stamp.
  const auto vs = test::read_kitti_stamps(d + "/velodyne_points/timestamps.txt");
  const auto v0 = test::read_kitti_stamps(d + "/velodyne_points/timestamps_start.txt");
  const auto v1 = test::read_kitti_stamps(d + "/velodyne_points/timestamps_end.txt");
  ASSERT_EQ(vs.size(), 30u);
  ASSERT_EQ(v0.size(), 30u);
  ASSERT_EQ(v1.size(), 30u);
  for (std::size_t i = 0; i < vs.size(); ++i) {
    EXPECT_LT(v0[i], vs[i]);
    EXPECT_LT(vs[i], v1[i]);
    EXPECT_EQ(vs[i], cam_stamps[i]);
    if (i + 1 < vs.size()) {
      EXPECT_EQ(v1[i], v0[i + 1]);
    }
  }
  for (int i : {0, 29}) {
    const std::vector<float> p = read_bin(d + "/velodyne_points/data/" + DriveLayout::data_file(i, "bin"));
    const std::size_t n = p.size() / 4;
    EXPECT_GT(n, 100000u);
    EXPECT_LT(n, 140000u);
    for (std::size_t k = 0; k < n; ++k) {
      const double r = std::sqrt(p[4 * k] * p[4 * k] + p[4 * k + 1] * p[4 * k + 1] + p[4 * k + 2] * p[4 * k + 2]);
      ASSERT_TRUE(r > 0.9 && r < 121.0) << k;
      ASSERT_TRUE(p[4 * k + 3] >= 0 && p[4 * k + 3] <= 1) << k;
      const double elev = std::asin(p[4 * k + 2] / r) * 180 / M_PI;
      ASSERT_TRUE(elev < 2.3 && elev > -25.2) << elev;
    }
  }
  // OXTS at 100 Hz from the first frame to the end of the last sweep, 30 values per packet.
  const auto os = test::read_kitti_stamps(d + "/oxts/timestamps.txt");
  EXPECT_EQ(os.size(), 296u);
  expect_increasing(os, 10000000, "oxts");
  EXPECT_EQ(os.front(), cam_stamps.front());
  EXPECT_EQ(files_in(d + "/oxts/data"), os.size());
  EXPECT_NO_THROW(parse_oxts(test::read_lines(d + "/oxts/data/0000000295.txt").at(0)));
  // Calibration in the real files' keys.
  auto cc = calib(run.dir + "/2011_09_26/calib_cam_to_cam.txt");
  ASSERT_EQ(cc["P_rect_00"].size(), 12u);
  EXPECT_DOUBLE_EQ(cc["P_rect_00"][0], 718.856);
  EXPECT_DOUBLE_EQ(cc["P_rect_00"][2], 607.1928);
  EXPECT_DOUBLE_EQ(cc["P_rect_00"][6], 185.2157);
  EXPECT_NEAR(cc["P_rect_01"][3], -718.856 * 0.54, 1e-9);
  EXPECT_EQ(cc["S_rect_00"], (std::vector<double>{1241, 376}));
  EXPECT_EQ(cc["R_rect_00"], (std::vector<double>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
  EXPECT_EQ(cc["D_00"], (std::vector<double>(5, 0.0)));
  auto iv = calib(run.dir + "/2011_09_26/calib_imu_to_velo.txt");
  EXPECT_EQ(iv["R"].size(), 9u);
  EXPECT_NEAR(iv["T"].at(2), -0.7997, 1e-3);  // KITTI's mounting: the Velodyne 0.8 m above the IMU
  auto vc = calib(run.dir + "/2011_09_26/calib_velo_to_cam.txt");
  EXPECT_EQ(vc["R"].size(), 9u);
  EXPECT_EQ(vc["T"].size(), 3u);
  EXPECT_EQ(vc["delta_f"].size(), 2u);
  // Ground truth: one pose per frame at the image stamps, from identity.
  const auto gt = read_tum(run.dir + "/ground_truth.tum");
  ASSERT_EQ(gt.size(), 30u);
  for (std::size_t i = 0; i < gt.size(); ++i) EXPECT_EQ(gt[i].stamp, cam_stamps[i]);
  EXPECT_LT(gt[0].pose.translation().norm(), 1e-9);
  // GPS: 10 Hz, 8 values per fix.
  const auto gs = test::read_kitti_stamps(d + "/gps/timestamps.txt");
  EXPECT_EQ(gs.size(), 30u);
  expect_increasing(gs, 100000000, "gps");
  std::istringstream fix(test::read_lines(d + "/gps/data/0000000000.txt").at(0));
  std::vector<double> f;
  for (double x; fix >> x;) f.push_back(x);
  ASSERT_EQ(f.size(), 8u);
  EXPECT_NEAR(f[0], 49.0069, 0.01);
  EXPECT_NEAR(f[1], 8.4037, 0.01);
  EXPECT_EQ(f[6], 1.0);
}

TEST(Output, DropsRemoveEachSensorOverItsSpan) {
  const test::RunResult& run = test::cached_run(
      "--trajectory loop --frames 30 --seed 7 --drop camera:1:1.5 --drop lidar:2:2.3 --drop imu:0.5:0.8 "
      "--drop gps:0:1 --lidar-azimuth-step 1 --supersample 1 --quiet",
      "drops");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string d = test::drive_dir(run.dir);
  const auto cam = test::read_kitti_stamps(d + "/image_00/timestamps.txt");
  EXPECT_EQ(cam.size(), 25u);
  EXPECT_EQ(files_in(d + "/image_00/data"), 25u);
  EXPECT_EQ(cam[10] - cam[9], 600000000);  // frames 10-14 are missing
  EXPECT_EQ(test::read_kitti_stamps(d + "/velodyne_points/timestamps.txt").size(), 27u);
  EXPECT_EQ(files_in(d + "/velodyne_points/data"), 27u);
  const auto ox = test::read_kitti_stamps(d + "/oxts/timestamps.txt");
  EXPECT_EQ(ox.size(), 296u - 30u);
  EXPECT_EQ(ox[50] - ox[49], 310000000);
  EXPECT_EQ(test::read_kitti_stamps(d + "/gps/timestamps.txt").size(), 20u);
  EXPECT_EQ(read_tum(run.dir + "/ground_truth.tum").size(), 30u);  // ground truth covers the gaps
}

TEST(Output, WithoutASensorItsFoldersAreAbsentAndTheOtherStreamsUnchanged) {
  const std::string common = "--trajectory loop --frames 30 --seed 7 --lidar-azimuth-step 1 --supersample 1 --quiet";
  const test::RunResult& all = test::cached_run(common, "with_all");
  const test::RunResult& gps_imu = test::cached_run(common + " --without camera --without lidar", "without");
  ASSERT_EQ(all.exit_code, 0) << all.output;
  ASSERT_EQ(gps_imu.exit_code, 0) << gps_imu.output;
  const std::string a = test::drive_dir(all.dir), b = test::drive_dir(gps_imu.dir);
  for (const char* s : {"image_00", "image_01", "velodyne_points"}) EXPECT_FALSE(fs::exists(b + "/" + s)) << s;
  for (const char* s : {"oxts/timestamps.txt", "gps/timestamps.txt", "gps/data/0000000010.txt", "oxts/data/0000000100.txt"}) {
    std::ifstream fa(a + "/" + s), fb(b + "/" + s);
    std::stringstream sa, sb;
    sa << fa.rdbuf();
    sb << fb.rdbuf();
    EXPECT_FALSE(sa.str().empty()) << s;
    EXPECT_EQ(sa.str(), sb.str()) << s;
  }
  EXPECT_EQ(read_tum(all.dir + "/ground_truth.tum").size(), read_tum(gps_imu.dir + "/ground_truth.tum").size());
}

std::map<std::string, std::string> all_files(const std::string& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::ifstream f(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    out[fs::relative(e.path(), root).string()] = ss.str();
  }
  return out;
}

TEST(Output, TheSameSeedGivesTheSameBytesWhateverTheThreads) {
  const std::string args = "--trajectory loop --frames 4 --lidar-azimuth-step 0.5 --quiet --seed 21";
  const test::RunResult a = test::run_sim(args + " --threads 1", "det_a");
  const test::RunResult b = test::run_sim(args + " --threads 2", "det_b");
  const test::RunResult c = test::run_sim("--trajectory loop --frames 4 --lidar-azimuth-step 0.5 --quiet --seed 22",
                                          "det_c");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto fa = all_files(a.dir), fb = all_files(b.dir), fc = all_files(c.dir);
  ASSERT_GT(fa.size(), 40u);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    ASSERT_TRUE(fb.count(name)) << name;
    EXPECT_TRUE(bytes == fb.at(name)) << name << " differs between runs with the same seed";
  }
  const std::string img = "2011_09_26/2011_09_26_drive_9001_extract/image_00/data/0000000003.png";
  const std::string bin = "2011_09_26/2011_09_26_drive_9001_extract/velodyne_points/data/0000000003.bin";
  EXPECT_NE(fa.at(img), fc.at(img));
  EXPECT_NE(fa.at(bin), fc.at(bin));
}

// Issue 12, defect 9: a drive written over an earlier one left the old frames beside the new ones.
TEST(Output, AnEarlierDriveIsRefusedUnlessForcedAndThenReplaced) {
  const std::string args = "--trajectory loop --frames 8 --lidar-azimuth-step 0.5 --quiet";
  const test::RunResult first = test::run_sim(args, "over");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::string images = first.dir + "/2011_09_26/2011_09_26_drive_9001_extract/image_00/data";
  const auto count = [&] {
    return std::distance(std::filesystem::directory_iterator(images), std::filesystem::directory_iterator{});
  };
  ASSERT_EQ(count(), 8);
  const test::RunResult refused = test::run_sim("--trajectory loop --frames 4 --quiet", "over");
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_EQ(std::count(refused.output.begin(), refused.output.end(), '\n'), 1) << refused.output;
  EXPECT_NE(refused.output.find("2011_09_26_drive_9001_extract: not empty (an earlier drive?); give --force"),
            std::string::npos)
      << refused.output;
  EXPECT_EQ(count(), 8);
  const test::RunResult forced = test::run_sim(args + " --frames 4 --force", "over");
  ASSERT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_EQ(count(), 4);
}

// Issue 12, defect 10: an interrupted fusion_sim left a drive that read as a shorter one. The drive is marked until
// its last file is written, and the KITTI raw reader refuses a marked drive.
TEST(Output, AnInterruptedDriveIsMarkedAndRefused) {
  const test::RunResult done = test::run_sim("--trajectory loop --frames 8 --lidar-azimuth-step 0.5 --quiet", "whole");
  ASSERT_EQ(done.exit_code, 0) << done.output;
  const std::string drive = "/2011_09_26/2011_09_26_drive_9001_extract";
  EXPECT_FALSE(std::filesystem::exists(done.dir + drive + "/INCOMPLETE"));

  const std::string out = test::temp_root() + "/cut";
  const pid_t pid = lvio::test::spawn({FUSION_SIM_EXE, "--trajectory", "loop", "--frames", "3000", "--quiet", "--out", out});
  ASSERT_GT(pid, 0);
  for (int i = 0; i < 400 && !std::filesystem::exists(out + drive + "/INCOMPLETE"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // into the frames
  kill(pid, SIGINT);
  int status = 0;  // killed by the signal, so only the wait itself is checked
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(std::filesystem::exists(out + drive + "/INCOMPLETE"));
  lvio::test::SourceHarness harness;
  kitti_raw::KittiRawSource source;
  try {
    harness.configure(source, kitti_raw::KittiRawSource::spec(), "{path: '" + out + drive + "'}");
    FAIL() << "an interrupted drive was read";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("incomplete drive (INCOMPLETE marker"), std::string::npos) << e.what();
  }
}

TEST(CommandLine, BadArgumentsGiveAOneLineError) {
  const std::vector<std::string> bad = {"--frames abc --out x",        "--frames 1 --out x",
                                        "--drop camera:5 --out x",     "--drop radar:1:2 --out x",
                                        "--drop imu:0:2 --out x",      "--gps-rate 20 --out x",
                                        "--texture-poor 3:1 --out x",  "--bogus --out x",
                                        "--frames 10",                 "--out x --image-noise -1",
                                        "--out x --origin 49,8",       "--out x --seed"};
  for (const std::string& args : bad) {
    const test::RunResult r = test::run_sim(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << ": " << r.output;
    EXPECT_EQ(r.output.rfind("fusion_sim: error: ", 0), 0u) << args << ": " << r.output;
  }
}

TEST(CommandLine, MissingKittiPosesNameTheLoop) {
  const test::RunResult r = test::run_sim("--data-dir /nonexistent/data --frames 5", "missing");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/data/kitti_odometry/poses/00.txt"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--trajectory loop"), std::string::npos) << r.output;
}

TEST(CommandLine, HelpGivesEveryOptionADefault) {
  const test::RunResult r = test::run_sim("--help");
  EXPECT_EQ(r.exit_code, 0);
  // Each option's text runs from its "  --" line to the next option; every one but the flags names a default.
  std::vector<std::string> blocks;
  std::istringstream in(r.output);
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("  --", 0) == 0 || l.rfind("  -h", 0) == 0) blocks.push_back(l);
    else if (!blocks.empty() && l.rfind("      ", 0) == 0) blocks.back() += " " + l;
  }
  int options = 0;
  for (const std::string& b : blocks) {
    if (b.rfind("  --out", 0) == 0 || b.rfind("  --quiet", 0) == 0 || b.rfind("  --force", 0) == 0 ||
        b.rfind("  -h", 0) == 0)
      continue;
    ++options;
    EXPECT_NE(b.find("[default"), std::string::npos) << b;
  }
  EXPECT_GT(options, 30);
}

TEST(Output, NoiseFreeOxtsFromTheFilesPreintegrateToTheGroundTruth) {
  const test::RunResult& run = test::cached_run(
      "--trajectory loop --frames 70 --seed 3 --acc-noise 0 --gyr-noise 0 --acc-walk 0 --gyr-walk 0 --acc-bias0 0 "
      "--gyr-bias0 0 --lidar-azimuth-step 2 --supersample 1 --quiet",
      "imu_clean");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string d = test::drive_dir(run.dir);
  const auto stamps = test::read_kitti_stamps(d + "/oxts/timestamps.txt");
  std::vector<OxtsRecord> ox;
  for (std::size_t i = 0; i < stamps.size(); ++i)
    ox.push_back(parse_oxts(test::read_lines(d + "/oxts/data/" + DriveLayout::data_file(static_cast<int>(i), "txt")).at(0)));
  const auto gt = read_tum(run.dir + "/ground_truth.tum");
  // Frame i is OXTS packet 10 i. Gravity and velocity in the ground truth's frame (the first body pose): the
  // OXTS world is east-north-up with heading 0, so v_local = (ve, vn, vu).
  const double g = 9.81007;
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(ox[0].pose.yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(ox[0].pose.pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(ox[0].pose.roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d g_gt = R0.transpose() * Eigen::Vector3d(0, 0, -g);
  for (int i : {35, 55}) {
    const int k0 = 10 * i;
    Eigen::Matrix3d dR = Eigen::Matrix3d::Identity();
    Eigen::Vector3d dv = Eigen::Vector3d::Zero(), dp = Eigen::Vector3d::Zero();
    const double dt = 0.01;
    for (int k = k0; k < k0 + 100; ++k) {
      const Eigen::Vector3d w = 0.5 * (ox[k].gyr_xyz + ox[k + 1].gyr_xyz);
      const Eigen::Matrix3d dR1 =
          dR * Eigen::AngleAxisd(w.norm() * dt, w.norm() > 0 ? w.normalized() : Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Vector3d a = 0.5 * (dR * ox[k].acc_xyz + dR1 * ox[k + 1].acc_xyz);
      dp += dv * dt + 0.5 * a * dt * dt;
      dv += a * dt;
      dR = dR1;
    }
    const Eigen::Vector3d v_world(ox[k0].ve, ox[k0].vn, ox[k0].vu);
    const Eigen::Vector3d vi = R0.transpose() * v_world;
    const Eigen::Isometry3d& Ti = gt[i].pose;
    const Eigen::Isometry3d& Tj = gt[i + 10].pose;
    const Eigen::Vector3d pj = Ti.translation() + vi * 1.0 + 0.5 * g_gt + Ti.linear() * dp;
    EXPECT_LT((pj - Tj.translation()).norm(), 5e-3) << "frame " << i;
    EXPECT_LT(Eigen::AngleAxisd((Ti.linear() * dR).transpose() * Tj.linear()).angle(), 1e-4) << "frame " << i;
    EXPECT_GT((Tj.translation() - Ti.translation()).norm(), 2.0);
  }
}

TEST(Output, LidarDegenerateStretchIsACorridorOfTwoWalls) {
  const test::RunResult& corridor = test::cached_run(
      "--trajectory loop --frames 25 --seed 7 --lidar-degenerate 0:100 --supersample 1 --quiet", "corridor");
  ASSERT_EQ(corridor.exit_code, 0) << corridor.output;
  const test::RunResult& town = test::loop_run();
  ASSERT_EQ(town.exit_code, 0) << town.output;
  auto on_walls = [](const std::string& dir) {
    const std::vector<float> p =
        read_bin(test::drive_dir(dir) + "/velodyne_points/data/" + DriveLayout::data_file(24, "bin"));
    int above = 0, walls = 0;
    for (std::size_t k = 0; k + 3 < p.size(); k += 4) {
      const float x = p[k], y = p[k + 1], z = p[k + 2];
      if (z < -1.2f || x < 2.0f || x > 30.0f) continue;  // above the ground, ahead
      ++above;
      // The corridor's inner faces: 8.0 m left and 5.0 m right of the path; the Velodyne is 0.32 m right of it.
      if (std::abs(y - 8.32f) < 0.2f || std::abs(y + 4.68f) < 0.2f) ++walls;
    }
    return above > 0 ? static_cast<double>(walls) / above : 0.0;
  };
  const double fc = on_walls(corridor.dir), ft = on_walls(town.dir);
  std::cout << "points ahead and above the ground on the two corridor planes: corridor " << fc << ", town " << ft
            << "\n";
  EXPECT_GT(fc, 0.95);
  EXPECT_LT(ft, 0.5);
}

}  // namespace
}  // namespace lvio::sim
