// EuRoC data.csv, read both as a camera's list and as the IMU's: every row is kept or named as a problem, and a
// kept IMU row is finite.

#include "fuzz_support.hpp"
#include "lvio/euroc/data_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = lvio::fuzz::ScratchDir::get();
  const std::string path = dir.write("data.csv", std::string(reinterpret_cast<const char*>(data), size));
  LVIO_FUZZ_EXPECT_NAMED({path}, {
    const auto cams = lvio::euroc::read_camera_csv(path);
    for (const std::string& p : cams.problems)
      LVIO_FUZZ_CHECK(p.find(path) != std::string::npos);
    const auto imu = lvio::euroc::read_imu_csv(path);
    for (const std::string& p : imu.problems)
      LVIO_FUZZ_CHECK(p.find(path) != std::string::npos);
    for (const auto& row : imu.rows)
      LVIO_FUZZ_CHECK(row.sample.accel.allFinite() && row.sample.gyro.allFinite());
  });
  return 0;
}
