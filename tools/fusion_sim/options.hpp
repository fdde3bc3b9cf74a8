#pragma once
// fusion_sim's command line. Every option has a unit and a default, printed by --help.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "camera.hpp"
#include "geodetic.hpp"
#include "gps.hpp"
#include "imu.hpp"
#include "lidar.hpp"
#include "town.hpp"
#include "trajectory.hpp"

namespace lvio::sim {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Drop {
  std::string sensor;  // camera, lidar, imu, gps
  Span span;           // s from the sequence start
};

struct SimOptions {
  std::string out;
  std::string trajectory = "kitti00";  // kitti00 (any kittiNN), loop, or a KITTI poses file
  std::string times;                   // stamps for a poses FILE (default: found next to it, else 10 Hz)
  std::string data_dir;                // where kitti_odometry/ is (default $LVIO_DATA_DIR or ../shared/data)
  int frames = 600;
  std::uint64_t seed = 1;
  int threads = 0;  // 0: all cores
  std::vector<Drop> drops;
  std::vector<Span> texture_poor, lidar_degenerate;
  bool with_camera = true, with_lidar = true;  // false: the sensor is not simulated at all (--without)
  CameraNoiseOptions camera;
  int supersample = 2;
  LidarOptions lidar;
  ImuOptions imu;
  GpsOptions gps;
  SmoothingOptions smoothing;
  std::string date = "2011_09_26";
  int drive = 9001;
  Geodetic origin{49.0069, 8.4037, 115.0};  // Karlsruhe
  double heading_deg = 0;                   // local x axis, degrees counter-clockwise from east
  bool quiet = false;
  bool force = false;  // replace a drive folder that is not empty
  bool help = false;

  std::vector<Span> drops_of(const std::string& sensor) const;
};

std::string usage();
// Throws UsageError with a one-line message.
SimOptions parse_options(int argc, const char* const* argv);

}  // namespace lvio::sim
