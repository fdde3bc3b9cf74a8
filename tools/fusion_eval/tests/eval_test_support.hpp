#pragma once
// Shared by the fusion_eval tests: synthetic trajectories, a seeded drift + noise perturbation, temp folders and
// running the fusion_eval binary or the numpy reference.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "lvio/source.hpp"

namespace lvio::eval::test {

namespace fs = std::filesystem;

// A folder under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name =
        std::string("lvio_eval_") + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name();
    for (char& c : name)
      if (c == '/') c = '_';
    dir_ = fs::temp_directory_path() / name;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }

 private:
  fs::path dir_;
};

inline Eigen::Isometry3d make_pose(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = r;
  p.translation() = t;
  return p;
}

inline Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// A smooth 3-D loop (about 2.7 km for n = 2500 at 10 Hz), heading along the tangent, with some pitch and roll.
inline std::vector<StampedPose> synthetic_ground_truth(std::size_t n = 2500, Timestamp t0 = 1403636580838555648LL,
                                                       Timestamp dt = 100000000LL) {
  std::vector<StampedPose> out;
  auto pos = [](double s) {
    return Eigen::Vector3d(300 * std::sin(s), 180 * std::sin(2 * s + 0.4), 12 * std::sin(3 * s) + 0.02 * s * s);
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double s = 2 * 3.14159265358979 * static_cast<double>(i) / static_cast<double>(n) * 1.05;
    const Eigen::Vector3d p = pos(s);
    const Eigen::Vector3d tangent = (pos(s + 1e-4) - pos(s - 1e-4)).normalized();
    const double yaw = std::atan2(tangent.y(), tangent.x());
    const double pitch = -std::asin(std::clamp(tangent.z(), -1.0, 1.0));
    const double roll = 0.05 * std::sin(7 * s);
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    StampedPose sp;
    sp.stamp = t0 + static_cast<Timestamp>(i) * dt;
    sp.pose = make_pose(r, p);
    out.push_back(sp);
  }
  return out;
}

// An odometry-like estimate: each relative motion of the ground truth with its length scaled by (1 + scale_drift),
// a heading drift about the body's `drift_axis`, and random rotation / translation noise per step; composed from
// `offset` · first pose, then white position noise, then a global scale.
struct Perturbation {
  std::uint64_t seed = 42;
  double scale_drift = 0.004;
  double heading_drift_per_step = 2e-5;  // rad
  Eigen::Vector3d drift_axis = Eigen::Vector3d::UnitZ();
  double rotation_noise = 2e-4;      // rad per step and axis
  double translation_noise = 0.004;  // m per step and axis
  double white_noise = 0.03;         // m per axis on the output positions
  double scale = 1.0;
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
};

inline std::vector<StampedPose> perturb(const std::vector<StampedPose>& gt, const Perturbation& p) {
  std::mt19937_64 rng(p.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  auto noise3 = [&](double sigma) {  // drawn in a fixed order (argument order is unspecified)
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) v(i) = sigma * unit(rng);
    return v;
  };
  std::vector<StampedPose> out;
  Eigen::Isometry3d e = p.offset * gt.front().pose;
  for (std::size_t k = 0; k < gt.size(); ++k) {
    if (k > 0) {
      const Eigen::Isometry3d rel = gt[k - 1].pose.inverse(Eigen::Isometry) * gt[k].pose;
      const Eigen::Matrix3d r =
          rel.linear() * exp_so3(p.drift_axis.normalized() * p.heading_drift_per_step + noise3(p.rotation_noise));
      const Eigen::Vector3d t = rel.translation() * (1 + p.scale_drift) + noise3(p.translation_noise);
      e = e * make_pose(r, t);
      e.linear() = Eigen::Quaterniond(e.linear()).normalized().toRotationMatrix();
    }
    StampedPose s;
    s.stamp = gt[k].stamp;
    s.pose = make_pose(e.linear(), p.scale * (e.translation() + noise3(p.white_noise)));
    out.push_back(s);
  }
  return out;
}

inline std::vector<Eigen::Isometry3d> poses_of(const std::vector<StampedPose>& s) {
  std::vector<Eigen::Isometry3d> out;
  for (const auto& p : s) out.push_back(p.pose);
  return out;
}

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs `argv` through the shell with stdout and stderr captured in files of `dir`.
inline CommandResult run(const std::vector<std::string>& argv, const TempDir& dir) {
  std::string cmd;
  for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + shell_quote(a);
  const std::string out = dir.path("cmd.out"), err = dir.path("cmd.err");
  cmd += " >" + shell_quote(out) + " 2>" + shell_quote(err);
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = status == -1 ? -1 : (WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

}  // namespace lvio::eval::test
