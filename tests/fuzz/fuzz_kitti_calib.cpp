// KITTI raw calibration: the input is calib_cam_to_cam.txt, calib_imu_to_velo.txt and calib_velo_to_cam.txt, cut
// by "@@@@" lines. Accepted files must give a usable calibration in both layouts: rigid transforms, positive
// focal lengths, whole positive image sizes.
#include <cmath>

#include "fuzz_support.hpp"
#include "lvio/kitti_raw/calibration.hpp"

namespace {

bool usable(const lvio::Calibration& c) {
  for (const auto& [name, ch] : c.channels) {
    if (!lvio::fuzz::is_rigid(ch.T_body_sensor) || !lvio::fuzz::is_rigid(ch.T_left_right)) return false;
    for (const lvio::CameraIntrinsics& k : ch.cameras)
      if (!lvio::fuzz::is_usable(k)) return false;
    for (const auto& [key, v] : ch.values)
      if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = lvio::fuzz::split_input(data, size, 3);
  const auto& dir = lvio::fuzz::ScratchDir::get();
  const lvio::kitti_raw::CalibFiles files = lvio::kitti_raw::CalibFiles::in(dir.path());
  dir.write("calib_cam_to_cam.txt", parts[0]);
  dir.write("calib_imu_to_velo.txt", parts[1]);
  dir.write("calib_velo_to_cam.txt", parts[2]);
  LVIO_FUZZ_EXPECT_NAMED((std::vector<std::string>{files.cam_to_cam, files.imu_to_velo, files.velo_to_cam}), {
    const lvio::kitti_raw::RawCalibration raw = lvio::kitti_raw::read_calibration(files);
    for (const auto layout : {lvio::kitti_raw::Layout::Sync, lvio::kitti_raw::Layout::Extract})
      LVIO_FUZZ_CHECK(usable(lvio::kitti_raw::make_calibration(raw, layout, 10.0)));
  });
  return 0;
}
