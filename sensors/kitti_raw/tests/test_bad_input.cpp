// Broken input: a missing folder or calibration is a one-line DatasetError naming the path; a corrupt PNG, a
// missing image, a truncated scan, a NaN packet and a malformed stamp are skipped with one-line warnings naming
// the file, and the run goes on.
#include <gtest/gtest.h>

#include "kitti_test_util.hpp"
#include "lvio/kitti_raw/velodyne.hpp"
#include "lvio/sensors/dataset_files.hpp"

namespace lvio::kitti_raw::test {
namespace {
namespace fs = std::filesystem;

bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == std::string::npos; }

// A three-frame copy of drive_0013 in `root`, calibration beside it.
std::string make_small_drive(const TempDir& root) {
  const fs::path src = lvio::test::data_path(kDrive13), day = lvio::test::data_path(kDay);
  const fs::path drive = root / "2011_09_26_drive_9999_sync";
  for (const char* f : {"calib_cam_to_cam.txt", "calib_imu_to_velo.txt", "calib_velo_to_cam.txt"})
    copy_into(day / f, root / f);
  for (const std::string s : {"image_00", "image_01", "oxts", "velodyne_points"}) {
    for (const char* t : {"timestamps.txt", "timestamps_start.txt", "timestamps_end.txt"})
      if (fs::exists(src / s / t)) write_text(drive / s / t, head(src / s / t, 3));
    const std::string ext = s == "oxts" ? ".txt" : s == "velodyne_points" ? ".bin" : ".png";
    for (int i = 0; i < 3; ++i) {
      const std::string name = "data/000000000" + std::to_string(i) + ext;
      copy_into(src / s / name, drive / s / name);
    }
  }
  return drive.string();
}

TEST(KittiBadInput, MissingFolderIsOneLineErrorNamingIt) {
  TempDir root("missing");
  const std::string path = (root / "2011_09_26_drive_0042_sync").string();
  try {
    configure(path);
    FAIL() << "no error for a missing folder";
  } catch (const sensors::DatasetError& e) {
    EXPECT_TRUE(one_line(e.what()));
    EXPECT_EQ(std::string(e.what()), path + ": KITTI raw drive folder not found");
  }
  fs::create_directories(path + "/image_00");
  try {
    configure(path);
    FAIL() << "no error for a folder without streams";
  } catch (const sensors::DatasetError& e) {
    EXPECT_TRUE(one_line(e.what()));
    EXPECT_EQ(std::string(e.what()).rfind(path + ": no KITTI raw stream found", 0), 0u) << e.what();
  }
}

// Found by fuzz_kitti_velodyne: a NaN reflectance came through on an otherwise valid return.
TEST(KittiBadInput, ReturnsWithANonFiniteValueAreDropped) {
  TempDir root("scan");
  const float values[] = {1, 2, 3, 0.5f, 4, 5, 6, std::nanf(""), 7, std::numeric_limits<float>::infinity(), 8, 0.1f};
  write_text(root / "scan.bin", std::string(reinterpret_cast<const char*>(values), sizeof values));
  std::string error;
  std::size_t dropped = 0;
  const auto points = read_velodyne_file((root / "scan.bin").string(), error, dropped);
  ASSERT_TRUE(points) << error;
  ASSERT_EQ(points->size(), 1u);
  EXPECT_EQ(points->front().intensity, 0.5f);
  EXPECT_EQ(dropped, 2u);
}

TEST(KittiBadInput, MissingOrIncompleteCalibrationIsOneLineErrorNamingTheFile) {
  LVIO_REQUIRE_DATA(kDrive13);
  TempDir root("calib");
  const std::string drive = make_small_drive(root);
  try {
    configure(drive, "calib_dir: '" + (root / "elsewhere").string() + "'");
    FAIL() << "no error for a missing calibration";
  } catch (const sensors::DatasetError& e) {
    EXPECT_TRUE(one_line(e.what()));
    EXPECT_EQ(std::string(e.what()),
              (root / "elsewhere/calib_cam_to_cam.txt").string() + ": KITTI calibration file not found");
  }
  fs::remove(root / "calib_imu_to_velo.txt");
  try {
    configure(drive);  // calib_dir defaults to the drive's parent
    FAIL() << "no error for a missing calib_imu_to_velo.txt";
  } catch (const sensors::DatasetError& e) {
    EXPECT_EQ(std::string(e.what()), (root / "calib_imu_to_velo.txt").string() + ": KITTI calibration file not found");
  }
  copy_into(fs::path(lvio::test::data_path(kDay)) / "calib_imu_to_velo.txt", root / "calib_imu_to_velo.txt");
  std::string cam = head(root / "calib_cam_to_cam.txt", 100);
  cam.erase(cam.find("P_rect_01"), cam.find('\n', cam.find("P_rect_01")) - cam.find("P_rect_01") + 1);
  write_text(root / "calib_cam_to_cam.txt", cam);
  try {
    configure(drive);
    FAIL() << "no error for a calibration without P_rect_01";
  } catch (const sensors::DatasetError& e) {
    EXPECT_EQ(std::string(e.what()), (root / "calib_cam_to_cam.txt").string() + ": key 'P_rect_01' not found");
  }
  // Issue 12, defect 4: a NaN in P_rect_00 made a run that never initialized and still "succeeded".
  std::string nan = head(fs::path(lvio::test::data_path(kDay)) / "calib_cam_to_cam.txt", 100);
  const std::size_t at = nan.find("P_rect_00: ") + 11;
  nan.replace(at, nan.find(' ', at) - at, "nan");  // fx
  write_text(root / "calib_cam_to_cam.txt", nan);
  try {
    configure(drive);
    FAIL() << "no error for a NaN in P_rect_00";
  } catch (const sensors::DatasetError& e) {
    EXPECT_TRUE(one_line(e.what()));
    EXPECT_NE(std::string(e.what()).find("calib_cam_to_cam.txt:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(": P_rect_00: value "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(" is not a finite number"), std::string::npos) << e.what();
  }
  // Found by fuzz_kitti_calib: values that parse but make no calibration were used as they were.
  const std::string day_cam = head(fs::path(lvio::test::data_path(kDay)) / "calib_cam_to_cam.txt", 100);
  auto with = [&](const std::string& key, const std::string& values) {
    std::string text = day_cam;
    const std::size_t at = text.find("\n" + key + ": ") + key.size() + 3;
    text.replace(at, text.find('\n', at) - at, values);
    write_text(root / "calib_cam_to_cam.txt", text);
  };
  const std::pair<std::string, std::string> broken[] = {
      {"R_rect_00", "1 0 0 0 1 0 0 0 2"},  // not a rotation
      {"R_01", "1 0 0 0 -1 0 0 0 1"},      // a reflection
      {"S_rect_00", "1242.5 375"},         // not whole pixels
      {"S_01", "-1392 512"},
      {"P_rect_01", "721.5 0 609.6 -387.6 0 0 172.9 0 0 0 1 0"},  // fy = 0
      {"T_01", "1e300 0 0"},
  };
  for (const auto& [key, values] : broken) {
    with(key, values);
    try {
      configure(drive);
      ADD_FAILURE() << "no error for " << key << ": " << values;
    } catch (const sensors::DatasetError& e) {
      EXPECT_TRUE(one_line(e.what()));
      EXPECT_EQ(std::string(e.what()).rfind((root / "calib_cam_to_cam.txt").string() + ": " + key + ": ", 0), 0u)
          << e.what();
    }
  }
}

TEST(KittiBadInput, BrokenFramesAreSkippedWithWarningsNamingTheFile) {
  LVIO_REQUIRE_DATA(kDrive13);
  TempDir root("frames");
  const fs::path drive = make_small_drive(root);
  write_text(drive / "image_00/data/0000000001.png", "this is not a PNG file\n");
  fs::remove(drive / "image_01/data/0000000002.png");
  const fs::path scan = drive / "velodyne_points/data/0000000002.bin";
  const auto truncated = fs::file_size(scan) - 5;
  fs::resize_file(scan, truncated);
  std::string packet = head(drive / "oxts/data/0000000001.txt", 1);
  write_text(drive / "oxts/data/0000000001.txt", "nan" + packet.substr(packet.find(' ')));
  std::string velo = head(drive / "velodyne_points/timestamps.txt", 3);
  write_text(drive / "velodyne_points/timestamps.txt", "2011-09-26 garbage\n" + velo.substr(velo.find('\n') + 1));

  auto run = configure(drive.string());
  const auto all = run->drain();
  EXPECT_EQ(of_type<StereoImages>(all, "stereo").size(), 1u);  // frame 0 only
  EXPECT_EQ(of_type<PointCloud>(all, "velodyne").size(), 1u);  // frame 1 only
  EXPECT_EQ(of_type<ImuSample>(all, "imu").size(), 2u);
  EXPECT_EQ(of_type<GnssFix>(all, "gps").size(), 2u);
  EXPECT_EQ(run->source->ground_truth().size(), 2u);  // no pose for frame 1: its packet is bad

  const auto warnings = run->harness->warnings().entries();
  for (const auto& [kind, e] : warnings) {
    EXPECT_TRUE(one_line(e.first_message)) << kind;
    std::printf("[ KITTI    ] %s ×%lld: %s\n", kind.c_str(), static_cast<long long>(e.count), e.first_message.c_str());
  }
  EXPECT_EQ(run->warning("image"), "source: " + (drive / "image_00/data/0000000001.png").string() +
                                       ": corrupt or unsupported image; stereo frame skipped");
  EXPECT_EQ(warnings.at("source.image").count, 2);  // and the missing right image of frame 2
  EXPECT_EQ(run->warning("velodyne"), "source: " + (drive / "velodyne_points/data/0000000002.bin").string() +
                                          ": truncated scan: " + std::to_string(truncated) +
                                          " bytes is not a multiple of 16 (x y z r float32); "
                                          "scan skipped");
  EXPECT_EQ(run->warning("oxts"),
            "source: " + (drive / "oxts/data/0000000001.txt").string() + ":1: field lat is not finite; packet skipped");
  EXPECT_EQ(
      run->warning("timestamp").rfind("source: " + (drive / "velodyne_points/timestamps.txt").string() + ":1: ", 0), 0u)
      << run->warning("timestamp");
  EXPECT_NE(run->warning("ground_truth").find((drive / "image_00/data/0000000001.png").string()), std::string::npos);
}

// Issue 12, defects 5 and 6: a missing or empty image_00/timestamps.txt left the run to say only that no frame
// pose came; a short one dropped the frames past its end silently.
TEST(KittiBadInput, MissingEmptyOrShortTimestampsAreNamed) {
  LVIO_REQUIRE_DATA(kDrive13);
  TempDir root("stamps");
  const fs::path drive = make_small_drive(root);
  const fs::path stamps = drive / "image_00/timestamps.txt";
  const std::string all = head(stamps, 3);
  fs::remove(stamps);
  EXPECT_EQ(configure(drive.string())->warning("timestamp"),
            "source: " + stamps.string() + ": missing, though data/ holds 3 files; the stream image_00 is off");
  write_text(stamps, "");
  auto empty = configure(drive.string());
  EXPECT_EQ(empty->warning("timestamp"),
            "source: " + stamps.string() + ": empty, though data/ holds 3 files; the stream image_00 is off");
  EXPECT_TRUE(of_type<StereoImages>(empty->drain(), "stereo").empty());
  write_text(stamps, all.substr(0, all.rfind('\n', all.size() - 2) + 1));  // the first two lines
  auto short_run = configure(drive.string());
  EXPECT_EQ(short_run->warning("timestamp"),
            "source: " + stamps.string() + ": 2 stamps for 3 files in data/; the last 1 are not read");
  EXPECT_EQ(of_type<StereoImages>(short_run->drain(), "stereo").size(), 2u);
}

}  // namespace
}  // namespace lvio::kitti_raw::test
