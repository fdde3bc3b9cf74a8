#include <Eigen/Cholesky>
#include <cmath>

#include "lvio/ros1/conversions.hpp"

namespace lvio::ros1 {

std::optional<ImuSample> to_imu(const sensor_msgs::Imu& msg, std::string& error) {
  ImuSample s;
  s.accel = {msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z};
  s.gyro = {msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z};
  if (!s.accel.allFinite() || !s.gyro.allFinite()) {
    error = "non-finite IMU sample";
    return std::nullopt;
  }
  return s;
}

std::optional<GnssFix> to_fix(const sensor_msgs::NavSatFix& msg, double default_sigma, std::string& error) {
  using sensor_msgs::NavSatFix;
  using sensor_msgs::NavSatStatus;
  GnssFix f;
  f.latitude_deg = msg.latitude;
  f.longitude_deg = msg.longitude;
  f.altitude_m = msg.altitude;
  if (!std::isfinite(f.latitude_deg) || !std::isfinite(f.longitude_deg) || !std::isfinite(f.altitude_m)) {
    error = "fix without a position (NaN latitude, longitude or altitude)";
    return std::nullopt;
  }
  if (std::abs(f.latitude_deg) > 90 || std::abs(f.longitude_deg) > 180) {
    error = "fix out of range (latitude " + std::to_string(f.latitude_deg) + ", longitude " +
            std::to_string(f.longitude_deg) + ")";
    return std::nullopt;
  }
  switch (msg.status.status) {
    case NavSatStatus::STATUS_NO_FIX:
      f.status = GnssStatus::NoFix;
      break;
    case NavSatStatus::STATUS_FIX:
      f.status = GnssStatus::Single;
      break;
    case NavSatStatus::STATUS_SBAS_FIX:
      f.status = GnssStatus::Sbas;
      break;
    case NavSatStatus::STATUS_GBAS_FIX:
      f.status = GnssStatus::Dgps;
      break;
    default:
      error = "unknown fix status " + std::to_string(msg.status.status);
      return std::nullopt;
  }
  const auto& c = msg.position_covariance;
  switch (msg.position_covariance_type) {
    case NavSatFix::COVARIANCE_TYPE_UNKNOWN:
      f.covariance_enu = Eigen::Matrix3d::Identity() * default_sigma * default_sigma;
      break;
    case NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN:
      f.covariance_enu = Eigen::Vector3d(c[0], c[4], c[8]).asDiagonal();
      break;
    case NavSatFix::COVARIANCE_TYPE_APPROXIMATED:
    case NavSatFix::COVARIANCE_TYPE_KNOWN:
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) f.covariance_enu(r, k) = c[static_cast<std::size_t>(3 * r + k)];
      break;
    default:
      error = "unknown position_covariance_type " + std::to_string(msg.position_covariance_type);
      return std::nullopt;
  }
  // A covariance is symmetric positive definite; anything else makes the GPS factor's square-root information
  // undefined. Within rounding of symmetric is accepted, and made exactly symmetric before the test.
  const Eigen::Matrix3d C = f.covariance_enu;
  bool valid = C.allFinite() && C.diagonal().minCoeff() > 0 && C.isApprox(C.transpose(), 1e-9);
  if (valid) {
    f.covariance_enu = 0.5 * C + 0.5 * C.transpose();
    valid = Eigen::LLT<Eigen::Matrix3d>(f.covariance_enu).info() == Eigen::Success;
  }
  if (!valid) {
    error = "position covariance is not symmetric positive definite (diagonal " + std::to_string(C(0, 0)) + ", " +
            std::to_string(C(1, 1)) + ", " + std::to_string(C(2, 2)) + " m²)";
    return std::nullopt;
  }
  return f;
}

}  // namespace lvio::ros1
