#include "lvio/trajectory_io.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "lvio/atomic_file.hpp"

namespace lvio {

std::string format_stamp(Timestamp t) {
  const char* sign = t < 0 ? "-" : "";
  const auto a = static_cast<unsigned long long>(t < 0 ? -t : t);
  return fmt::format("{}{}.{:09d}", sign, a / 1000000000ull, a % 1000000000ull);
}

void write_tum(const std::string& path, const std::vector<StampedPose>& poses) {
  AtomicFile f(path);
  for (const auto& p : poses) {
    const Eigen::Vector3d t = p.pose.translation();
    const Eigen::Quaterniond q(p.pose.rotation());
    f.write(fmt::format("{} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f}\n", format_stamp(p.stamp), t.x(), t.y(),
                        t.z(), q.x(), q.y(), q.z(), q.w()));
  }
  f.commit();
}

void write_kitti(const std::string& path, const std::vector<StampedPose>& poses) {
  AtomicFile f(path);
  for (const auto& p : poses) {
    const Eigen::Matrix<double, 3, 4> m = p.pose.matrix().topRows<3>();
    std::string line;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) line += fmt::format("{}{:.9e}", line.empty() ? "" : " ", m(r, c));
    f.write(line + "\n");
  }
  f.commit();
}

void write_euroc(const std::string& path, const std::vector<StampedPose>& poses) {
  AtomicFile f(path);
  f.write("#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n");
  for (const auto& p : poses) {
    const Eigen::Vector3d t = p.pose.translation();
    const Eigen::Quaterniond q(p.pose.rotation());
    f.write(fmt::format("{},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f}\n", p.stamp, t.x(), t.y(), t.z(), q.w(),
                        q.x(), q.y(), q.z()));
  }
  f.commit();
}

}  // namespace lvio

namespace lvio {
namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty() || sep == ',') out.push_back(cur);
    cur.clear();
  };
  for (char c : line) {
    if (c == '\r') continue;
    if (sep == ' ' ? (c == ' ' || c == '\t') : c == sep) {
      flush();
    } else {
      cur += c;
    }
  }
  if (!cur.empty() || (sep == ',' && !out.empty())) flush();
  return out;
}

double number(const std::string& s, const std::string& where) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    throw std::runtime_error(where + ": expected a number, got '" + s + "'");
  return v;
}

// Calls fn(fields, "file:line") for each non-empty, non-comment line.
template <class Fn>
void for_each_row(const std::string& path, char sep, Fn&& fn) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open trajectory file");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    fn(split(line, sep), path + ":" + std::to_string(n));
  }
}

StampedPose make_pose(Timestamp t, const Eigen::Vector3d& p, Eigen::Quaterniond q, const std::string& where) {
  if (std::abs(q.norm() - 1.0) > 1e-3) throw std::runtime_error(where + ": quaternion is not unit length");
  StampedPose s;
  s.stamp = t;
  s.pose.linear() = q.normalized().toRotationMatrix();
  s.pose.translation() = p;
  return s;
}

Timestamp stamp_of(const std::string& s, const std::string& where) {
  Timestamp t = 0;
  if (!parse_stamp(s, t)) throw std::runtime_error(where + ": expected a time stamp in seconds, got '" + s + "'");
  return t;
}

}  // namespace

bool parse_stamp(const std::string& text, Timestamp& out) {
  constexpr double kMaxSeconds = static_cast<double>(kMaxTimestampSeconds);
  std::string s = text;
  bool negative = false;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
    negative = s[0] == '-';
    s = s.substr(1);
  }
  const auto e = s.find_first_of("eE");
  if (e != std::string::npos) {  // scientific notation: fall back to double, exact enough for such files
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (*end != '\0' || !(std::abs(v) < kMaxSeconds)) return false;
    out = from_seconds(v);
    return true;
  }
  const auto dot = s.find('.');
  const std::string whole = s.substr(0, dot);
  std::string frac = dot == std::string::npos ? "" : s.substr(dot + 1);
  if (whole.empty() && frac.empty()) return false;
  for (char c : whole + frac)
    if (c < '0' || c > '9') return false;
  if (whole.size() > 10 || (!whole.empty() && static_cast<double>(std::stoll(whole)) >= kMaxSeconds)) return false;
  frac = (frac + "000000000").substr(0, 9);
  const Timestamp ns = (whole.empty() ? 0 : std::stoll(whole)) * 1000000000LL + std::stoll(frac);
  out = negative ? -ns : ns;
  return true;
}

std::vector<StampedPose> read_tum(const std::string& path) {
  std::vector<StampedPose> out;
  for_each_row(path, ' ', [&](const std::vector<std::string>& f, const std::string& where) {
    if (f.size() != 8)
      throw std::runtime_error(where + ": TUM line needs 8 values (t x y z qx qy qz qw), got " +
                               std::to_string(f.size()));
    const Eigen::Vector3d p(number(f[1], where), number(f[2], where), number(f[3], where));
    const Eigen::Quaterniond q(number(f[7], where), number(f[4], where), number(f[5], where), number(f[6], where));
    out.push_back(make_pose(stamp_of(f[0], where), p, q, where));
  });
  return out;
}

std::vector<StampedPose> read_kitti(const std::string& path, const std::vector<Timestamp>& stamps) {
  std::vector<StampedPose> out;
  for_each_row(path, ' ', [&](const std::vector<std::string>& f, const std::string& where) {
    if (f.size() != 12)
      throw std::runtime_error(where + ": KITTI pose line needs 12 values (3x4 row-major), got " +
                               std::to_string(f.size()));
    Eigen::Matrix<double, 3, 4> m;
    for (int i = 0; i < 12; ++i) m(i / 4, i % 4) = number(f[i], where);
    const std::size_t i = out.size();
    if (!stamps.empty() && i >= stamps.size())
      throw std::runtime_error(where + ": more poses than time stamps (" + std::to_string(stamps.size()) + ")");
    StampedPose s;
    s.stamp = stamps.empty() ? from_seconds(static_cast<double>(i)) : stamps[i];
    // Re-orthonormalize: the files carry 9 significant digits.
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.leftCols<3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
    if (R.determinant() < 0) throw std::runtime_error(where + ": rotation has a negative determinant");
    if ((R - m.leftCols<3>()).norm() > 1e-3) throw std::runtime_error(where + ": not a rotation matrix");
    s.pose.linear() = R;
    s.pose.translation() = m.col(3);
    out.push_back(s);
  });
  if (!stamps.empty() && out.size() != stamps.size())
    throw std::runtime_error(path + ": " + std::to_string(out.size()) + " poses but " + std::to_string(stamps.size()) +
                             " time stamps");
  return out;
}

std::vector<StampedPose> read_euroc(const std::string& path) {
  std::vector<StampedPose> out;
  for_each_row(path, ',', [&](const std::vector<std::string>& f, const std::string& where) {
    if (f.size() < 8)
      throw std::runtime_error(where + ": EuRoC line needs at least 8 values (t_ns, p, q_wxyz), got " +
                               std::to_string(f.size()));
    Timestamp t = 0;
    try {
      std::size_t used = 0;
      t = std::stoll(f[0], &used);
      if (used != f[0].size()) throw std::invalid_argument(f[0]);
    } catch (const std::exception&) {
      throw std::runtime_error(where + ": expected a stamp in integer nanoseconds, got '" + f[0] + "'");
    }
    const Eigen::Vector3d p(number(f[1], where), number(f[2], where), number(f[3], where));
    const Eigen::Quaterniond q(number(f[4], where), number(f[5], where), number(f[6], where), number(f[7], where));
    out.push_back(make_pose(t, p, q, where));
  });
  return out;
}

std::vector<Timestamp> read_times(const std::string& path) {
  std::vector<Timestamp> out;
  for_each_row(path, ' ', [&](const std::vector<std::string>& f, const std::string& where) {
    if (f.size() != 1) throw std::runtime_error(where + ": expected one time stamp per line");
    out.push_back(stamp_of(f[0], where));
  });
  return out;
}

const char* trajectory_format_name(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::Tum:
      return "tum";
    case TrajectoryFormat::Kitti:
      return "kitti";
    case TrajectoryFormat::Euroc:
      return "euroc";
  }
  return "?";
}

TrajectoryFormat detect_trajectory_format(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open trajectory file");
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (line.find(',') != std::string::npos) return TrajectoryFormat::Euroc;
    const auto n = split(line, ' ').size();
    if (n == 8) return TrajectoryFormat::Tum;
    if (n == 12) return TrajectoryFormat::Kitti;
    throw std::runtime_error(path + ": unknown trajectory format: " + std::to_string(n) +
                             " columns (TUM has 8, KITTI 12, EuRoC is comma-separated)");
  }
  throw std::runtime_error(path + ": trajectory file is empty");
}

std::vector<StampedPose> read_trajectory(const std::string& path) {
  switch (detect_trajectory_format(path)) {
    case TrajectoryFormat::Tum:
      return read_tum(path);
    case TrajectoryFormat::Kitti:
      return read_kitti(path);
    case TrajectoryFormat::Euroc:
      return read_euroc(path);
  }
  return {};
}

}  // namespace lvio
