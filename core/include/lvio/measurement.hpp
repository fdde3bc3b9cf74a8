#pragma once
// Measurement types that sources publish and plugins consume. Core never looks inside a payload beyond basic
// sanity checks, so a new sensor kind travels as CustomData without any change here.
#include <Eigen/Core>
#include <any>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace lvio {

// Nanoseconds in the source's own clock. Integer so that stamps round-trip exactly into the output files.
using Timestamp = std::int64_t;
// The whole seconds a Timestamp holds either side of 0 (±9.22e9 s: the years 1678 to 2262); readers reject stamps
// beyond, whose conversion would overflow.
inline constexpr std::int64_t kMaxTimestampSeconds = std::numeric_limits<Timestamp>::max() / 1'000'000'000 - 1;
inline double to_seconds(Timestamp t) { return static_cast<double>(t) * 1e-9; }
inline Timestamp from_seconds(double s) { return static_cast<Timestamp>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

// 8-bit grayscale, row-major, no padding. Core stays free of OpenCV; plugins wrap `pixels` without copying.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};

// A synchronized (left, right) pair; both images share the measurement's stamp.
struct StereoImages {
  Image left;
  Image right;
};

// One IMU reading in the IMU frame: specific force in m/s², angular rate in rad/s.
struct ImuSample {
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
};

// One lidar return in the sensor frame. `time_offset` is seconds after the cloud's stamp (NaN when unknown),
// `ring` the laser index (-1 when unknown); deskewing and range images need both.
struct LidarPoint {
  float x = 0, y = 0, z = 0;
  float intensity = 0;
  float time_offset = 0;
  std::int16_t ring = -1;
};

struct PointCloud {
  std::vector<LidarPoint> points;
  bool has_time = false;
  bool has_ring = false;
};

enum class GnssStatus { NoFix, Single, Sbas, Dgps, RtkFloat, RtkFixed };

// A GNSS fix in WGS84 with its covariance in the local east-north-up frame (m²).
struct GnssFix {
  double latitude_deg = 0;
  double longitude_deg = 0;
  double altitude_m = 0;
  Eigen::Matrix3d covariance_enu = Eigen::Matrix3d::Identity();
  GnssStatus status = GnssStatus::NoFix;
  int satellites = 0;
};

// Any other kind of measurement. `type` names the payload so a consumer can check before any_cast.
struct CustomData {
  std::string type;
  std::any value;
};

using Payload = std::variant<StereoImages, ImuSample, PointCloud, GnssFix, CustomData>;

// What the scheduler carries: immutable once published, shared by every subscriber.
struct Measurement {
  Timestamp stamp = 0;
  std::string channel;
  Payload payload;
};
using MeasurementPtr = std::shared_ptr<const Measurement>;

// Human-readable payload kind, used in logs and in channel type checks.
const char* payload_kind(const Payload& payload);

// Empty when the measurement is usable; otherwise why not (non-finite values, empty image, ...).
std::string validate_measurement(const Measurement& m);

}  // namespace lvio
