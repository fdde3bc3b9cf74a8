#include "lvio/kitti_raw/calibration.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <map>

#include "lvio/kitti_raw/velodyne.hpp"
#include "lvio/sensors/dataset_files.hpp"

namespace lvio::kitti_raw {
namespace {

using sensors::DatasetError;

// "KEY: numbers" lines of one calibration file; other lines (calib_time: ...) are kept as text and only parsed
// when asked for.
class KeyFile {
 public:
  explicit KeyFile(std::string path) : path_(std::move(path)) {
    sensors::require_file(path_, "KITTI calibration file");
    const auto lines = sensors::read_lines(path_);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const auto colon = lines[i].find(':');
      if (colon == std::string::npos) continue;
      entries_[lines[i].substr(0, colon)] = {lines[i].substr(colon + 1), i + 1};
    }
  }
  std::vector<double> get(const std::string& key, std::size_t count) const {
    const auto it = entries_.find(key);
    if (it == entries_.end()) throw DatasetError(path_ + ": key '" + key + "' not found");
    const std::string where = path_ + ":" + std::to_string(it->second.second) + ": " + key;
    auto v = sensors::parse_numbers(it->second.first, where);
    if (v.size() != count)
      throw DatasetError(where + ": expected " + std::to_string(count) + " numbers, got " + std::to_string(v.size()));
    for (std::size_t k = 0; k < v.size(); ++k)
      if (!std::isfinite(v[k]))
        throw DatasetError(where + ": value " + std::to_string(k + 1) + " is not a finite number");
    return v;
  }
  const std::string& path() const { return path_; }
  template <int R, int C>
  Eigen::Matrix<double, R, C> matrix(const std::string& key) const {
    const auto v = get(key, R * C);
    Eigen::Matrix<double, R, C> m;
    for (int r = 0; r < R; ++r)
      for (int c = 0; c < C; ++c) m(r, c) = v[static_cast<std::size_t>(r * C + c)];  // row-major
    return m;
  }

 private:
  std::string path_;
  std::map<std::string, std::pair<std::string, std::size_t>> entries_;
};

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1;
    r = u * svd.matrixV().transpose();
  }
  return r;
}

// The files print rotations to 7 digits; anything further from one is not a rotation.
constexpr double kRotationTolerance = 1e-4;
// Sensors on one vehicle: a lever arm beyond this is a unit or format error.
constexpr double kMaxLeverArm = 100.0;      // m
constexpr double kMaxImageSide = 100000.0;  // px

Eigen::Matrix3d rotation(const KeyFile& f, const std::string& key) {
  const Eigen::Matrix3d m = f.matrix<3, 3>(key);
  const Eigen::Matrix3d r = nearest_rotation(m);
  if (!((m - r).norm() <= kRotationTolerance) || !(m.determinant() > 0))
    throw DatasetError(f.path() + ": " + key + ": not a rotation matrix (distance to the nearest rotation " +
                       std::to_string((m - r).norm()) + ", determinant " + std::to_string(m.determinant()) + ")");
  return r;
}

Eigen::Vector3d lever_arm(const KeyFile& f, const std::string& key) {
  const Eigen::Vector3d t = f.matrix<3, 1>(key);
  if (!(t.norm() <= kMaxLeverArm))
    throw DatasetError(f.path() + ": " + key + ": translation of " + std::to_string(t.norm()) + " m (expected at most " +
                       std::to_string(static_cast<int>(kMaxLeverArm)) + " m)");
  return t;
}

Eigen::Isometry3d rigid(const KeyFile& f, const std::string& r, const std::string& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation(f, r);
  T.translation() = lever_arm(f, t);
  return T;
}

Eigen::Vector2d image_size(const KeyFile& f, const std::string& key) {
  const Eigen::Vector2d s = f.matrix<2, 1>(key);
  for (int i = 0; i < 2; ++i)
    if (!(s[i] >= 1 && s[i] <= kMaxImageSide) || s[i] != std::floor(s[i]))
      throw DatasetError(f.path() + ": " + key + ": expected the image's width and height in whole pixels, got " +
                         std::to_string(s[0]) + " " + std::to_string(s[1]));
  return s;
}

// fx, fy > 0 with a finite inverse: the projection's left 3 × 3 block is K (or K·R).
template <int C>
Eigen::Matrix<double, 3, C> projection(const KeyFile& f, const std::string& key) {
  const Eigen::Matrix<double, 3, C> m = f.template matrix<3, C>(key);
  const Eigen::Matrix3d k = m.template leftCols<3>();
  if (!(k(0, 0) > 0) || !(k(1, 1) > 0) || !k.inverse().allFinite() || !(k.inverse() * m).allFinite())
    throw DatasetError(f.path() + ": " + key + ": expected positive focal lengths and an invertible camera matrix");
  return m;
}

CameraIntrinsics rectified(const Eigen::Matrix<double, 3, 4>& P, const Eigen::Vector2d& size) {
  CameraIntrinsics k;
  k.width = static_cast<int>(size.x());
  k.height = static_cast<int>(size.y());
  k.fx = P(0, 0);
  k.fy = P(1, 1);
  k.cx = P(0, 2);
  k.cy = P(1, 2);
  return k;
}

CameraIntrinsics raw(const Eigen::Matrix3d& K, const std::array<double, 5>& D, const Eigen::Vector2d& size) {
  CameraIntrinsics k;
  k.width = static_cast<int>(size.x());
  k.height = static_cast<int>(size.y());
  k.fx = K(0, 0);
  k.fy = K(1, 1);
  k.cx = K(0, 2);
  k.cy = K(1, 2);
  k.distorted = true;
  k.radtan = {D[0], D[1], D[2], D[3]};
  k.k3 = D[4];
  return k;
}

}  // namespace

const char* layout_name(Layout layout) { return layout == Layout::Sync ? "sync" : "extract"; }

CalibFiles CalibFiles::in(const std::string& dir) {
  return {dir + "/calib_cam_to_cam.txt", dir + "/calib_imu_to_velo.txt", dir + "/calib_velo_to_cam.txt"};
}

RawCalibration read_calibration(const CalibFiles& files) {
  const KeyFile cam(files.cam_to_cam), imu(files.imu_to_velo), velo(files.velo_to_cam);
  RawCalibration c;
  c.T_velo_imu = rigid(imu, "R", "T");
  c.T_cam0_velo = rigid(velo, "R", "T");
  c.R_rect_00 = rotation(cam, "R_rect_00");
  c.P_rect_00 = projection<4>(cam, "P_rect_00");
  c.P_rect_01 = projection<4>(cam, "P_rect_01");
  c.S_rect_00 = image_size(cam, "S_rect_00");
  c.S_rect_01 = image_size(cam, "S_rect_01");
  c.S_00 = image_size(cam, "S_00");
  c.S_01 = image_size(cam, "S_01");
  c.K_00 = projection<3>(cam, "K_00");
  c.K_01 = projection<3>(cam, "K_01");
  const auto d0 = cam.get("D_00", 5), d1 = cam.get("D_01", 5);
  std::copy(d0.begin(), d0.end(), c.D_00.begin());
  std::copy(d1.begin(), d1.end(), c.D_01.begin());
  c.T_cam1_cam0 = rigid(cam, "R_01", "T_01");
  if (!(T_cam0_cam1(c, Layout::Sync).translation().norm() <= kMaxLeverArm))
    throw DatasetError(files.cam_to_cam + ": P_rect_01: the stereo baseline it gives is beyond " +
                       std::to_string(static_cast<int>(kMaxLeverArm)) + " m");
  return c;
}

Eigen::Isometry3d T_imu_velo(const RawCalibration& c) { return c.T_velo_imu.inverse(); }

Eigen::Isometry3d T_imu_cam0(const RawCalibration& c, Layout layout) {
  Eigen::Isometry3d T_cam_velo = c.T_cam0_velo;
  if (layout == Layout::Sync) T_cam_velo = Eigen::Isometry3d(c.R_rect_00) * c.T_cam0_velo;
  return (T_cam_velo * c.T_velo_imu).inverse();
}

Eigen::Isometry3d T_cam0_cam1(const RawCalibration& c, Layout layout) {
  if (layout == Layout::Extract) return c.T_cam1_cam0.inverse();
  // P_rect_01 = K [I | t] maps rectified camera-0 coordinates: x_rect1 = x_rect0 + t, t = K⁻¹ · P_rect_01(:, 3).
  const Eigen::Vector3d t = c.P_rect_01.leftCols<3>().inverse() * c.P_rect_01.col(3);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = -t;
  return T;
}

Calibration make_calibration(const RawCalibration& c, Layout layout, double imu_rate_hz) {
  Calibration cal;
  cal.body_frame = "imu";
  ChannelCalibration& stereo = cal.channels["stereo"];
  stereo.T_body_sensor = T_imu_cam0(c, layout);
  stereo.T_left_right = T_cam0_cam1(c, layout);
  stereo.values["baseline_m"] = stereo.T_left_right.translation().norm();
  if (layout == Layout::Sync) {
    stereo.rectified = true;
    stereo.cameras = {rectified(c.P_rect_00, c.S_rect_00), rectified(c.P_rect_01, c.S_rect_01)};
  } else {
    stereo.rectified = false;
    stereo.cameras = {raw(c.K_00, c.D_00, c.S_00), raw(c.K_01, c.D_01, c.S_01)};
  }
  ChannelCalibration& velo = cal.channels["velodyne"];
  velo.T_body_sensor = T_imu_velo(c);
  const RingModel ring;
  velo.values["rings"] = ring.rows;
  velo.values["vertical_resolution_deg"] = ring.vertical_resolution_deg;
  velo.values["bottom_angle_deg"] = ring.bottom_angle_deg;
  ImuNoise noise;
  noise.accel_noise_density = kAccelNoise;
  noise.gyro_noise_density = kGyroNoise;
  noise.accel_random_walk = kAccelWalk;
  noise.gyro_random_walk = kGyroWalk;
  noise.rate_hz = imu_rate_hz;
  cal.channels["imu"].imu = noise;
  cal.channels["gps"];  // the OXTS position is the IMU's: identity lever arm
  return cal;
}

}  // namespace lvio::kitti_raw
