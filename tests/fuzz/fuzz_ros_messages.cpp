// ROS1 messages as a bag stores them: the first byte picks sensor_msgs/Image, PointCloud2, Imu or NavSatFix, the
// rest is the serialized message. It is decoded with its lengths checked, then converted as the bag source does.
// What converts is usable: an image of width × height pixels, finite points, samples and fixes, and a fix's
// covariance positive definite.
#include <Eigen/Cholesky>
#include <cmath>

#include "fuzz_support.hpp"
#include "lvio/ros1/conversions.hpp"
#include "lvio/ros1/decode.hpp"

namespace {

template <class Msg, class Check>
void run(std::vector<std::uint8_t>& bytes, Check check) {
  Msg msg;
  std::string error;
  if (!lvio::ros1::decode(bytes, msg, error)) {
    LVIO_FUZZ_CHECK(!error.empty());
    return;
  }
  check(msg);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  std::string error;
  switch (data[0] % 4) {
    case 0:
      run<sensor_msgs::Image>(bytes, [&](const sensor_msgs::Image& m) {
        const auto img = lvio::ros1::to_gray(m, error);
        if (!img) return;
        LVIO_FUZZ_CHECK(img->width > 0 && img->height > 0);
        LVIO_FUZZ_CHECK(img->pixels.size() == static_cast<std::size_t>(img->width) * img->height);
      });
      break;
    case 1:
      run<sensor_msgs::PointCloud2>(bytes, [&](const sensor_msgs::PointCloud2& m) {
        const auto cloud = lvio::ros1::to_cloud(m, error);
        if (!cloud) return;
        for (const lvio::LidarPoint& p : cloud->points)
          LVIO_FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
      });
      break;
    case 2:
      run<sensor_msgs::Imu>(bytes, [&](const sensor_msgs::Imu& m) {
        const auto s = lvio::ros1::to_imu(m, error);
        if (s) LVIO_FUZZ_CHECK(s->accel.allFinite() && s->gyro.allFinite());
      });
      break;
    default:
      run<sensor_msgs::NavSatFix>(bytes, [&](const sensor_msgs::NavSatFix& m) {
        const auto f = lvio::ros1::to_fix(m, 5.0, error);
        if (!f) return;
        LVIO_FUZZ_CHECK(std::isfinite(f->latitude_deg) && std::isfinite(f->longitude_deg) &&
                        std::isfinite(f->altitude_m));
        LVIO_FUZZ_CHECK(f->covariance_enu.isApprox(f->covariance_enu.transpose()));
        LVIO_FUZZ_CHECK(Eigen::LLT<Eigen::Matrix3d>(f->covariance_enu).info() == Eigen::Success);
      });
  }
  return 0;
}
