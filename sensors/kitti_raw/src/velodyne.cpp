#include "lvio/kitti_raw/velodyne.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "lvio/sensors/dataset_files.hpp"

namespace lvio::kitti_raw {
namespace fs = std::filesystem;

namespace {

// The ring of a point without a trigonometric call: ring k starts where the elevation reaches the bottom angle plus
// (k − ½) rows, so the ring is the number of those starts at or below the point's elevation, compared as tangents
// (tan is increasing on (−90°, 90°)). A sweep has ~120k points, and atan2 with hypot per point was a tenth of a
// whole run's CPU time.
class RingTable {
 public:
  explicit RingTable(const RingModel& model) {
    for (int k = 1; k < model.rows; ++k) {
      const double start_deg = model.bottom_angle_deg + (k - 0.5) * model.vertical_resolution_deg;
      starts_.push_back(start_deg >= 90.0    ? HUGE_VAL
                        : start_deg <= -90.0 ? -HUGE_VAL
                                             : std::tan(start_deg * M_PI / 180.0));
    }
  }
  std::int16_t operator()(double x, double y, double z) const {
    const double horizontal = std::sqrt(x * x + y * y);
    const double slope = horizontal > 0 ? z / horizontal : (z > 0 ? HUGE_VAL : z < 0 ? -HUGE_VAL : 0.0);
    return static_cast<std::int16_t>(std::upper_bound(starts_.begin(), starts_.end(), slope) - starts_.begin());
  }

 private:
  std::vector<double> starts_;  // ascending
};

}  // namespace

std::int16_t ring_of(double x, double y, double z, const RingModel& model) { return RingTable(model)(x, y, z); }

double time_offset_of(double x, double y, const SweepTiming& sweep) {
  const double fraction = (M_PI - std::atan2(y, x)) / (2.0 * M_PI);  // 0 at the rear (θ = +π), 1 at θ = −π
  return sweep.start + fraction * (sweep.end - sweep.start);
}

namespace {

bool read_bin(const std::string& path, std::vector<float>& values, std::string& error) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) {
    error = path + ": cannot read the scan: " + ec.message();
    return false;
  }
  if (size % 16 != 0) {
    error = path + ": truncated scan: " + std::to_string(size) + " bytes is not a multiple of 16 (x y z r float32)";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  values.resize(size / 4);
  if (!in || !in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(size))) {
    error = path + ": cannot read the scan";
    return false;
  }
  return true;
}

bool read_txt(const std::string& path, std::vector<float>& values, std::string& error) {
  try {
    const auto lines = sensors::read_lines(path);
    values.reserve(lines.size() * 4);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const auto v = sensors::parse_numbers(lines[i], path + ":" + std::to_string(i + 1));
      if (v.size() != 4) {
        error = path + ":" + std::to_string(i + 1) + ": expected 4 numbers (x y z reflectance), got " +
                std::to_string(v.size());
        return false;
      }
      for (double d : v) values.push_back(static_cast<float>(d));
    }
  } catch (const sensors::DatasetError& e) {
    error = e.what();
    return false;
  }
  return true;
}

}  // namespace

std::optional<std::vector<LidarPoint>> read_velodyne_file(const std::string& path, std::string& error,
                                                          std::size_t& dropped) {
  dropped = 0;
  if (!fs::is_regular_file(path)) {
    error = path + ": scan file not found";
    return std::nullopt;
  }
  std::vector<float> v;
  const bool ok = fs::path(path).extension() == ".txt" ? read_txt(path, v, error) : read_bin(path, v, error);
  if (!ok) return std::nullopt;
  std::vector<LidarPoint> points;
  points.reserve(v.size() / 4);
  for (std::size_t i = 0; i + 3 < v.size(); i += 4) {
    if (!std::isfinite(v[i]) || !std::isfinite(v[i + 1]) || !std::isfinite(v[i + 2]) || !std::isfinite(v[i + 3])) {
      ++dropped;
      continue;
    }
    LidarPoint p;
    p.x = v[i];
    p.y = v[i + 1];
    p.z = v[i + 2];
    p.intensity = v[i + 3];
    points.push_back(p);
  }
  if (points.empty()) {
    error = path + ": scan has no points";
    return std::nullopt;
  }
  return points;
}

PointCloud make_cloud(std::vector<LidarPoint> points, const std::optional<SweepTiming>& sweep, const RingModel& model) {
  PointCloud c;
  c.points = std::move(points);
  const RingTable ring(model);
  for (auto& p : c.points) {
    p.ring = ring(p.x, p.y, p.z);
    p.time_offset = sweep ? static_cast<float>(time_offset_of(p.x, p.y, *sweep)) : std::nanf("");
  }
  c.has_ring = true;
  c.has_time = sweep.has_value();
  return c;
}

}  // namespace lvio::kitti_raw
