#include "options.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace lvio::sim {

std::vector<Span> SimOptions::drops_of(const std::string& sensor) const {
  std::vector<Span> s;
  for (const Drop& d : drops)
    if (d.sensor == sensor) s.push_back(d.span);
  return s;
}

std::string usage() {
  std::ostringstream u;
  u << "usage: fusion_sim --out DIR [--trajectory kitti00|loop|FILE] [--frames N] [--seed S] [options]\n"
       "\n"
       "Writes a simulated drive in the KITTI raw extract layout: grey stereo (10 Hz), HDL-64 scans (10 Hz),\n"
       "OXTS/IMU (100 Hz), GPS fixes, calibration, and DIR/ground_truth.tum. See docs/simulator.md.\n"
       "\n"
       "Sequence\n"
       "  --out DIR                 output folder (required)\n"
       "  --trajectory T            kitti00 (or kittiNN: KITTI odometry ground truth NN), loop (built-in urban\n"
       "                            loop, no data needed), or a KITTI poses FILE          [default kitti00]\n"
       "  --times FILE              stamps (s) for a poses FILE        [default sequences/NN/times.txt, else 10 Hz]\n"
       "  --data-dir DIR            folder holding kitti_odometry/     [default $LVIO_DATA_DIR or ../shared/data]\n"
       "  --frames N                camera frames (10 Hz)                                   [default 600]\n"
       "  --seed S                  seed of the town and of every noise stream              [default 1]\n"
       "  --threads N               worker threads, 0 = all cores                           [default 0]\n"
       "  --cutoff HZ               trajectory smoothing cutoff frequency (Hz)              [default 1.0]\n"
       "  --date YYYY_MM_DD         recording date (folder names, stamps from 12:00:00 UTC) [default 2011_09_26]\n"
       "  --drive N                 drive number in the folder name                         [default 9001]\n"
       "  --origin LAT,LON,ALT      geodetic origin of the drive (deg, deg, m)       [default 49.0069,8.4037,115]\n"
       "  --heading DEG             heading of the local x axis (deg ccw from east)        [default 0]\n"
       "\n"
       "Scenario (times in s from the first frame)\n"
       "  --drop SENSOR:T0:T1       no data from SENSOR (camera|lidar|imu|gps) in [T0,T1) (s); repeatable\n"
       "                                                                                  [default none]\n"
       "  --texture-poor T0:T1      flat grey facades, ground, vegetation along the route in [T0,T1) (s); repeatable\n"
       "                                                                                  [default none]\n"
       "  --lidar-degenerate T0:T1  a featureless walled corridor instead of the town in [T0,T1) (s); repeatable\n"
       "                                                                                  [default none]\n"
       "  --without SENSOR          no SENSOR (camera|lidar) at all: no folder, nothing rendered; repeatable\n"
       "                                                                                  [default none]\n"
       "\n"
       "Camera\n"
       "  --exposure-change A       amplitude of the log exposure gain (1)                  [default 0.25]\n"
       "  --image-noise DN          sensor noise at mid grey (grey levels, 1 sigma)         [default 2.0]\n"
       "  --blur PX                 optical blur sigma (px)                                 [default 0.5]\n"
       "  --vignetting V            relative fall-off at the corners (1)                    [default 0.2]\n"
       "  --supersample N           samples per pixel along each axis (anti-aliasing)       [default 2]\n"
       "\n"
       "Lidar\n"
       "  --lidar-noise M           range noise (m, 1 sigma)                                [default 0.02]\n"
       "  --lidar-dropout P         probability of a lost return (1)                        [default 0.005]\n"
       "  --lidar-azimuth-step DEG  azimuth between firings (deg)                           [default 0.18]\n"
       "\n"
       "IMU (100 Hz; noise densities, discretized as sigma*sqrt(rate) and walk/sqrt(rate))\n"
       "  --acc-noise D             accelerometer white noise (m/s^2/sqrt(Hz))              [default 0.1]\n"
       "  --gyr-noise D             gyroscope white noise (rad/s/sqrt(Hz))                  [default 0.01]\n"
       "  --acc-walk D              accelerometer bias random walk (m/s^3/sqrt(Hz))         [default 0.001]\n"
       "  --gyr-walk D              gyroscope bias random walk (rad/s^2/sqrt(Hz))           [default 0.0001]\n"
       "  --acc-bias0 B             initial accelerometer bias (m/s^2, 1 sigma per axis)    [default 0.02]\n"
       "  --gyr-bias0 B             initial gyroscope bias (rad/s, 1 sigma per axis)        [default 0.0005]\n"
       "  --gravity G               gravity magnitude (m/s^2)                               [default 9.81007]\n"
       "\n"
       "GPS (written to gps/, separate from the OXTS ground truth)\n"
       "  --gps-rate HZ             fix rate (Hz, 1-10)                                     [default 10]\n"
       "  --gps-noise M             white horizontal noise per axis (m, 1 sigma)            [default 1.0]\n"
       "  --gps-vnoise M            white vertical noise (m, 1 sigma)                       [default 2.0]\n"
       "  --gps-bias M              correlated horizontal error (m, 1 sigma)                [default 0.5]\n"
       "  --gps-bias-time S         its correlation time (s)                                [default 60]\n"
       "  --gps-outliers P          probability of a multipath outlier per fix (1)          [default 0.02]\n"
       "  --gps-outlier-size M      largest outlier jump (m; jumps are 5 m to this)         [default 30]\n"
       "\n"
       "  --quiet                   no progress output\n"
       "  --force                   replace the drive folder if it is not empty (refused otherwise)\n"
       "  -h, --help                this text\n";
  return u.str();
}

namespace {

double number(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw UsageError(flag + ": expected a number, got '" + text + "'");
  return v;
}

double positive(const std::string& flag, const std::string& text) {
  const double v = number(flag, text);
  if (!(v > 0)) throw UsageError(flag + ": must be > 0, got '" + text + "'");
  return v;
}

double non_negative(const std::string& flag, const std::string& text) {
  const double v = number(flag, text);
  if (v < 0) throw UsageError(flag + ": must be >= 0, got '" + text + "'");
  return v;
}

long integer(const std::string& flag, const std::string& text, long lo, long hi) {
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < lo || v > hi)
    throw UsageError(flag + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "], got '" + text + "'");
  return static_cast<long>(v);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

Span span(const std::string& flag, const std::string& a, const std::string& b, const std::string& whole) {
  const double t0 = number(flag, a), t1 = number(flag, b);
  if (t0 < 0 || !(t1 > t0)) throw UsageError(flag + ": expected T0:T1 with 0 <= T0 < T1, got '" + whole + "'");
  return {t0, t1};
}

}  // namespace

SimOptions parse_options(int argc, const char* const* argv) {
  SimOptions o;
  auto value = [&](int& i, const std::string& flag) -> std::string {
    if (i + 1 >= argc) throw UsageError(flag + " needs a value");
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      o.help = true;
    } else if (a == "--out") {
      o.out = value(i, a);
    } else if (a == "--trajectory") {
      o.trajectory = value(i, a);
    } else if (a == "--times") {
      o.times = value(i, a);
    } else if (a == "--data-dir") {
      o.data_dir = value(i, a);
    } else if (a == "--frames") {
      o.frames = static_cast<int>(integer(a, value(i, a), 2, 100000));
    } else if (a == "--seed") {
      const std::string v = value(i, a);
      char* end = nullptr;
      const unsigned long long s = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || v[0] == '-') throw UsageError(a + ": expected a non-negative integer, got '" + v + "'");
      o.seed = s;
    } else if (a == "--threads") {
      o.threads = static_cast<int>(integer(a, value(i, a), 0, 256));
    } else if (a == "--cutoff") {
      o.smoothing.cutoff_hz = positive(a, value(i, a));
      if (o.smoothing.cutoff_hz > 4.0) throw UsageError(a + ": at most 4 Hz (the knots are 0.1 s apart)");
    } else if (a == "--date") {
      o.date = value(i, a);
    } else if (a == "--drive") {
      o.drive = static_cast<int>(integer(a, value(i, a), 0, 9999));
    } else if (a == "--origin") {
      const std::string v = value(i, a);
      const auto p = split(v, ',');
      if (p.size() != 3) throw UsageError(a + ": expected LAT,LON,ALT, got '" + v + "'");
      o.origin = {number(a, p[0]), number(a, p[1]), number(a, p[2])};
      if (std::abs(o.origin.lat) > 80 || std::abs(o.origin.lon) > 180)
        throw UsageError(a + ": latitude must be within +-80 deg and longitude within +-180 deg");
    } else if (a == "--heading") {
      o.heading_deg = number(a, value(i, a));
    } else if (a == "--drop") {
      const std::string v = value(i, a);
      const auto p = split(v, ':');
      if (p.size() != 3) throw UsageError(a + ": expected SENSOR:T0:T1, got '" + v + "'");
      if (p[0] != "camera" && p[0] != "lidar" && p[0] != "imu" && p[0] != "gps")
        throw UsageError(a + ": sensor must be camera, lidar, imu or gps, got '" + p[0] + "'");
      o.drops.push_back({p[0], span(a, p[1], p[2], v)});
    } else if (a == "--without") {
      const std::string v = value(i, a);
      if (v != "camera" && v != "lidar") throw UsageError(a + ": sensor must be camera or lidar, got '" + v + "'");
      (v == "camera" ? o.with_camera : o.with_lidar) = false;
    } else if (a == "--texture-poor" || a == "--lidar-degenerate") {
      const std::string v = value(i, a);
      const auto p = split(v, ':');
      if (p.size() != 2) throw UsageError(a + ": expected T0:T1, got '" + v + "'");
      (a == "--texture-poor" ? o.texture_poor : o.lidar_degenerate).push_back(span(a, p[0], p[1], v));
    } else if (a == "--exposure-change") {
      o.camera.exposure_change = non_negative(a, value(i, a));
    } else if (a == "--image-noise") {
      o.camera.noise = non_negative(a, value(i, a));
    } else if (a == "--blur") {
      o.camera.blur = non_negative(a, value(i, a));
    } else if (a == "--vignetting") {
      o.camera.vignetting = non_negative(a, value(i, a));
      if (o.camera.vignetting >= 1) throw UsageError(a + ": must be < 1");
    } else if (a == "--supersample") {
      o.supersample = static_cast<int>(integer(a, value(i, a), 1, 4));
    } else if (a == "--lidar-noise") {
      o.lidar.range_noise = non_negative(a, value(i, a));
    } else if (a == "--lidar-dropout") {
      o.lidar.dropout = non_negative(a, value(i, a));
      if (o.lidar.dropout >= 1) throw UsageError(a + ": must be < 1");
    } else if (a == "--lidar-azimuth-step") {
      o.lidar.azimuth_step_deg = positive(a, value(i, a));
      if (o.lidar.azimuth_step_deg < 0.05 || o.lidar.azimuth_step_deg > 2)
        throw UsageError(a + ": must be within [0.05, 2] deg");
    } else if (a == "--acc-noise") {
      o.imu.acc_noise = non_negative(a, value(i, a));
    } else if (a == "--gyr-noise") {
      o.imu.gyr_noise = non_negative(a, value(i, a));
    } else if (a == "--acc-walk") {
      o.imu.acc_walk = non_negative(a, value(i, a));
    } else if (a == "--gyr-walk") {
      o.imu.gyr_walk = non_negative(a, value(i, a));
    } else if (a == "--acc-bias0") {
      o.imu.acc_bias0 = non_negative(a, value(i, a));
    } else if (a == "--gyr-bias0") {
      o.imu.gyr_bias0 = non_negative(a, value(i, a));
    } else if (a == "--gravity") {
      o.imu.gravity = positive(a, value(i, a));
    } else if (a == "--gps-rate") {
      o.gps.rate = positive(a, value(i, a));
      if (o.gps.rate < 1 || o.gps.rate > 10) throw UsageError(a + ": must be within [1, 10] Hz");
    } else if (a == "--gps-noise") {
      o.gps.sigma_h = non_negative(a, value(i, a));
    } else if (a == "--gps-vnoise") {
      o.gps.sigma_v = non_negative(a, value(i, a));
    } else if (a == "--gps-bias") {
      o.gps.bias_sigma = non_negative(a, value(i, a));
    } else if (a == "--gps-bias-time") {
      o.gps.bias_time = positive(a, value(i, a));
    } else if (a == "--gps-outliers") {
      o.gps.outlier_prob = non_negative(a, value(i, a));
      if (o.gps.outlier_prob > 1) throw UsageError(a + ": must be within [0, 1]");
    } else if (a == "--gps-outlier-size") {
      o.gps.outlier_max = positive(a, value(i, a));
      if (o.gps.outlier_max < 5) throw UsageError(a + ": must be >= 5 m");
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--force") {
      o.force = true;
    } else {
      throw UsageError("unknown argument '" + a + "' (see --help)");
    }
  }
  if (!o.help && o.out.empty()) throw UsageError("--out DIR is required (see --help)");
  for (const Drop& d : o.drops)
    if (d.sensor == "imu" && d.span.first <= 0.0)
      throw UsageError("--drop imu:" + std::to_string(d.span.first) +
                       ":...: an IMU drop must start after 0 (the first OXTS packet is the ground truth's origin)");
  return o;
}

}  // namespace lvio::sim
