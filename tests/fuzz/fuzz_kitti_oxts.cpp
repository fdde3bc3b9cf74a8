// KITTI raw OXTS: each line of the input is one oxts/data/*.txt file's packet, parsed and converted to the IMU
// sample and the GNSS fix the source emits. A rejected line's error names the file; an accepted packet converts
// to finite values.
#include <cmath>
#include <sstream>

#include "fuzz_support.hpp"
#include "lvio/kitti_raw/oxts.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(in, line);) {
    std::string error;
    const auto p = lvio::kitti_raw::parse_oxts_line(line, "0000000000.txt", error);
    if (!p) {
      LVIO_FUZZ_CHECK(error.find("0000000000.txt") != std::string::npos);
      continue;
    }
    const lvio::ImuSample imu = lvio::kitti_raw::to_imu(*p);
    const lvio::GnssFix fix = lvio::kitti_raw::to_gnss(*p);
    LVIO_FUZZ_CHECK(imu.accel.allFinite() && imu.gyro.allFinite());
    LVIO_FUZZ_CHECK(std::isfinite(fix.latitude_deg) && std::isfinite(fix.longitude_deg) &&
                    std::isfinite(fix.altitude_m) && fix.covariance_enu.allFinite());
  }
  return 0;
}
