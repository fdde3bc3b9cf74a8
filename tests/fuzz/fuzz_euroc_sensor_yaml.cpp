// EuRoC sensor.yaml, read as a camera's, as the IMU's and as a bare sensor pose. What is accepted is usable: a
// rigid T_BS, positive focal lengths and image size, positive noise densities and rate.
#include <cmath>

#include "fuzz_support.hpp"
#include "lvio/euroc/sensor_yaml.hpp"

namespace {

bool positive(double v) { return v > 0 && std::isfinite(v); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = lvio::fuzz::ScratchDir::get();
  const std::string path = dir.write("sensor.yaml", std::string(reinterpret_cast<const char*>(data), size));
  LVIO_FUZZ_EXPECT_NAMED({path}, {
    const auto cam = lvio::euroc::read_camera_yaml(path);
    LVIO_FUZZ_CHECK(lvio::fuzz::is_rigid(cam.T_BS));
    LVIO_FUZZ_CHECK(lvio::fuzz::is_usable(cam.intrinsics));
    LVIO_FUZZ_CHECK(positive(cam.rate_hz));
  });
  LVIO_FUZZ_EXPECT_NAMED({path}, {
    const auto imu = lvio::euroc::read_imu_yaml(path);
    const auto& n = imu.noise;
    for (double v : {n.accel_noise_density, n.gyro_noise_density, n.accel_random_walk, n.gyro_random_walk, n.rate_hz})
      LVIO_FUZZ_CHECK(positive(v));
    LVIO_FUZZ_CHECK(lvio::fuzz::is_rigid(imu.T_BS));
  });
  LVIO_FUZZ_EXPECT_NAMED({path}, LVIO_FUZZ_CHECK(lvio::fuzz::is_rigid(lvio::euroc::read_sensor_pose(path))));
  return 0;
}
