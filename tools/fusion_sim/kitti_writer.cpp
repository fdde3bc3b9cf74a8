#include "kitti_writer.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

namespace lvio::sim {
namespace {

// Days since 1970-01-01 of a proleptic Gregorian date (Howard Hinnant's days_from_civil).
std::int64_t days_from_civil(int y, unsigned m, unsigned d) {
  y -= m <= 2;
  const int era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return static_cast<std::int64_t>(era) * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

void civil_from_days(std::int64_t z, int& y, unsigned& m, unsigned& d) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = doy - (153 * mp + 2) / 5 + 1;
  m = mp < 10 ? mp + 3 : mp - 9;
  y = static_cast<int>(yoe) + static_cast<int>(era) * 400 + (m <= 2);
}

void ensure_open(const std::ofstream& f, const std::string& path) {
  if (!f) throw std::runtime_error("cannot write " + path);
}

}  // namespace

std::string DriveLayout::drive_dir() const {
  char buf[32];
  std::snprintf(buf, sizeof buf, "_drive_%04d_extract", drive);
  return date_dir() + "/" + date + buf;
}

std::string DriveLayout::data_file(int index, const std::string& ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%010d.%s", index, ext.c_str());
  return buf;
}

Timestamp date_epoch(const std::string& date, int hour, int minute, int second) {
  int y = 0;
  unsigned m = 0, d = 0;
  char extra = 0;
  if (date.size() != 10 || std::sscanf(date.c_str(), "%4d_%2u_%2u%c", &y, &m, &d, &extra) != 3 || m < 1 || m > 12 ||
      d < 1 || d > 31)
    throw std::invalid_argument("date must be YYYY_MM_DD, got '" + date + "'");
  const std::int64_t days = days_from_civil(y, m, d);
  return (days * 86400 + hour * 3600 + minute * 60 + second) * 1000000000LL;
}

std::string format_kitti_time(Timestamp t) {
  const std::int64_t ns_per_day = 86400LL * 1000000000LL;
  std::int64_t days = t / ns_per_day, rem = t % ns_per_day;
  if (rem < 0) {
    rem += ns_per_day;
    --days;
  }
  int y;
  unsigned m, d;
  civil_from_days(days, y, m, d);
  const std::int64_t secs = rem / 1000000000LL, ns = rem % 1000000000LL;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02u-%02u %02d:%02d:%02d.%09lld", y, m, d, static_cast<int>(secs / 3600),
                static_cast<int>(secs / 60 % 60), static_cast<int>(secs % 60), static_cast<long long>(ns));
  return buf;
}

bool parse_kitti_time(const std::string& text, Timestamp& out) {
  int y, hh, mm, ss, n = 0;
  unsigned mo, d;
  char frac[16] = {0};
  if (std::sscanf(text.c_str(), "%4d-%2u-%2u %2d:%2d:%2d.%15[0-9]%n", &y, &mo, &d, &hh, &mm, &ss, frac, &n) != 7)
    return false;
  if (static_cast<std::size_t>(n) != text.size()) return false;
  std::string f(frac);
  if (f.size() > 9) return false;
  while (f.size() < 9) f += '0';
  out = (days_from_civil(y, mo, d) * 86400 + hh * 3600 + mm * 60 + ss) * 1000000000LL + std::stoll(f);
  return true;
}

void make_layout_dirs(const DriveLayout& layout, bool camera, bool lidar) {
  namespace fs = std::filesystem;
  std::vector<const char*> streams{"oxts/data", "gps/data"};
  if (camera) streams.insert(streams.end(), {"image_00/data", "image_01/data"});
  if (lidar) streams.push_back("velodyne_points/data");
  for (const char* s : streams) fs::create_directories(layout.stream_dir(s));
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  ensure_open(f, path);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + path);
}

void write_timestamps(const std::string& path, const std::vector<Timestamp>& stamps) {
  std::string s;
  s.reserve(stamps.size() * 30);
  for (Timestamp t : stamps) s += format_kitti_time(t) + "\n";
  write_text(path, s);
}

std::string format_values(const std::vector<double>& v) {
  std::string out;
  char buf[40];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.12e", i ? " " : "", v[i]);
    out += buf;
  }
  return out;
}

void write_calibration(const DriveLayout& layout, const Rig& rig) {
  const PinholeCamera& c = rig.camera;
  const std::vector<double> S = {static_cast<double>(c.width), static_cast<double>(c.height)};
  const std::vector<double> K = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  const std::vector<double> D = {0, 0, 0, 0, 0};
  const std::vector<double> I = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::string s = "calib_time: 01-Jan-2000 00:00:00\ncorner_dist: 9.950000e-02\n";
  // Cameras 00/01 (grey, written) and 02/03 (colour, not rendered) on one rectified baseline; x offsets as
  // KITTI's: 0, -b for the grey pair, +0.06, 0.06 - b for the colour pair.
  const double tx[4] = {0.0, -rig.baseline, 0.06, 0.06 - rig.baseline};
  for (int k = 0; k < 4; ++k) {
    char id[8];
    std::snprintf(id, sizeof id, "%02d", k);
    const std::vector<double> T = {tx[k], 0, 0};
    const std::vector<double> P = {c.fx, 0, c.cx, c.fx * tx[k], 0, c.fy, c.cy, 0, 0, 0, 1, 0};
    s += std::string("S_") + id + ": " + format_values(S) + "\n";
    s += std::string("K_") + id + ": " + format_values(K) + "\n";
    s += std::string("D_") + id + ": " + format_values(D) + "\n";
    s += std::string("R_") + id + ": " + format_values(I) + "\n";
    s += std::string("T_") + id + ": " + format_values(T) + "\n";
    s += std::string("S_rect_") + id + ": " + format_values(S) + "\n";
    s += std::string("R_rect_") + id + ": " + format_values(I) + "\n";
    s += std::string("P_rect_") + id + ": " + format_values(P) + "\n";
  }
  write_text(layout.date_dir() + "/calib_cam_to_cam.txt", s);
  auto rt = [](const Eigen::Isometry3d& T) {
    std::vector<double> R, t;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) R.push_back(T.linear()(r, k));
    for (int r = 0; r < 3; ++r) t.push_back(T.translation()(r));
    return "R: " + format_values(R) + "\nT: " + format_values(t) + "\n";
  };
  write_text(layout.date_dir() + "/calib_imu_to_velo.txt",
             "calib_time: 01-Jan-2000 00:00:00\n" + rt(rig.velo_from_imu));
  write_text(layout.date_dir() + "/calib_velo_to_cam.txt",
             "calib_time: 01-Jan-2000 00:00:00\n" + rt(rig.cam0_from_velo) +
                 "delta_f: 0.000000e+00 0.000000e+00\ndelta_c: 0.000000e+00 0.000000e+00\n");
}

void write_velodyne_bin(const std::string& path, const LidarScan& scan) {
  std::ofstream f(path, std::ios::binary);
  ensure_open(f, path);
  static_assert(sizeof(LidarPoint4) == 16, "KITTI points are 4 float32");
  f.write(reinterpret_cast<const char*>(scan.points.data()),
          static_cast<std::streamsize>(scan.points.size() * sizeof(LidarPoint4)));
  if (!f) throw std::runtime_error("cannot write " + path);
}

void write_png(const std::string& path, const cv::Mat& image) {
  // Lossless whatever the settings. The sensor noise leaves deflate little to match: run-length matching at
  // level 1 is about 20 % faster than the default strategy and makes files 15 % smaller.
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE};
  if (!cv::imwrite(path, image, params)) throw std::runtime_error("cannot write " + path);
}

}  // namespace lvio::sim
