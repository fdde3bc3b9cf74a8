#include "lvio/kitti_raw/oxts.hpp"

#include <algorithm>
#include <cmath>

#include "lvio/sensors/dataset_files.hpp"

namespace lvio::kitti_raw {

namespace {
constexpr int kMaxStatusCode = 1000;
}  // namespace

std::optional<OxtsPacket> parse_oxts_line(const std::string& line, const std::string& where, std::string& error) {
  const auto parsed = sensors::try_parse_numbers(line, where, error);
  if (!parsed) return std::nullopt;
  const std::vector<double>& v = *parsed;
  if (v.size() != 30) {
    error = where + ": expected the 30 OXTS fields of dataformat.txt, got " + std::to_string(v.size());
    return std::nullopt;
  }
  static const char* const kNames[30] = {
      "lat", "lon", "alt", "roll",         "pitch",        "yaw",     "vn",      "ve",      "vf",      "vl",
      "vu",  "ax",  "ay",  "az",           "af",           "al",      "au",      "wx",      "wy",      "wz",
      "wf",  "wl",  "wu",  "pos_accuracy", "vel_accuracy", "navstat", "numsats", "posmode", "velmode", "orimode"};
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      error = where + ": field " + kNames[i] + " is not finite";
      return std::nullopt;
    }
    // Status codes and a satellite count: small whole numbers (dataformat.txt).
    if (i >= 25 && (v[i] != std::floor(v[i]) || v[i] < 0 || v[i] > kMaxStatusCode)) {
      error = where + ": field " + kNames[i] + " must be a whole number from 0 to " + std::to_string(kMaxStatusCode);
      return std::nullopt;
    }
  }
  if (std::abs(v[0]) > 90 || std::abs(v[1]) > 180) {
    error = where + ": latitude/longitude out of range";
    return std::nullopt;
  }
  OxtsPacket p;
  double* d[25] = {&p.lat, &p.lon, &p.alt, &p.roll, &p.pitch, &p.yaw,          &p.vn,          &p.ve, &p.vf,
                   &p.vl,  &p.vu,  &p.ax,  &p.ay,   &p.az,    &p.af,           &p.al,          &p.au, &p.wx,
                   &p.wy,  &p.wz,  &p.wf,  &p.wl,   &p.wu,    &p.pos_accuracy, &p.vel_accuracy};
  for (int i = 0; i < 25; ++i) *d[i] = v[static_cast<std::size_t>(i)];
  int* n[5] = {&p.navstat, &p.numsats, &p.posmode, &p.velmode, &p.orimode};
  for (int i = 0; i < 5; ++i) *n[i] = static_cast<int>(v[static_cast<std::size_t>(25 + i)]);
  return p;
}

ImuSample to_imu(const OxtsPacket& p) {
  ImuSample s;
  s.accel = Eigen::Vector3d(p.ax, p.ay, p.az);
  s.gyro = Eigen::Vector3d(p.wx, p.wy, p.wz);
  return s;
}

GnssStatus gnss_status(int posmode, int numsats) {
  if (numsats < 4) return GnssStatus::NoFix;
  switch (posmode) {
    case 2:
    case 3:
    case 12:
    case 13:
    case 20:
    case 21:
    case 25:
    case 26:
      return GnssStatus::Single;
    case 7:
      return GnssStatus::Sbas;
    case 4:
    case 8:
    case 14:
    case 18:
    case 22:
    case 27:
    case 30:
      return GnssStatus::Dgps;
    case 5:
    case 9:
    case 15:
    case 17:
    case 23:
    case 28:
    case 31:
      return GnssStatus::RtkFloat;
    case 6:
    case 16:
    case 24:
    case 29:
      return GnssStatus::RtkFixed;
    default:
      return GnssStatus::NoFix;
  }
}

GnssFix to_gnss(const OxtsPacket& p) {
  GnssFix f;
  f.latitude_deg = p.lat;
  f.longitude_deg = p.lon;
  f.altitude_m = p.alt;
  const double sigma = std::max(p.pos_accuracy, kMinPositionSigma);
  f.covariance_enu = Eigen::Matrix3d::Identity() * sigma * sigma;
  f.status = gnss_status(p.posmode, p.numsats);
  f.satellites = p.numsats;
  return f;
}

}  // namespace lvio::kitti_raw
