#pragma once
// One scan to the paper's lidar features: deskew into the body frame at a reference time, range image, ground
// (slope between adjacent beams, then a SAC plane), and plane points by the paper's curvature, voxel-downsampled.
#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "lvio/measurement.hpp"

namespace lvio::lidar {

// The range image's geometry. Rows come from the points' ring when the cloud has one, else from the elevation
// (row = round((elevation − bottom_angle) / vertical_resolution)); columns from the azimuth.
struct ScanModel {
  int rows = 64;                          // beams (HDL-64: 64, VLP-16: 16)
  int columns = 1800;                     // azimuth cells per turn
  double bottom_angle_deg = -24.9;        // elevation of row 0 (the lowest beam)
  double vertical_resolution_deg = 0.427; // elevation between rows
  double min_range = 3.0;                 // m; nearer returns (the vehicle itself) are dropped
  double max_range = 80.0;                // m
};

struct FeatureOptions {
  int ground_rows = 60;           // only beams below this row can be ground (HDL-64: 60 of 64)
  double ground_slope_deg = 10;   // max slope between vertically adjacent returns, in the body frame
  int sac_iterations = 100;       // RANSAC iterations of the ground plane fit
  double sac_distance = 0.1;      // m: ground candidates farther from the plane are not ground
  double curvature_a = 10;        // a in the paper's curvature
  int curvature_n = 5;            // n: 2n+1 neighbours along the ring
  double planar_threshold = 1.0;  // a point is planar when its curvature is below this
  double ground_voxel = 0.8;      // m, voxel leaf of the ground features (≤ 0: every ground return)
  double surface_voxel = 0.4;     // m, voxel leaf of the plane features (≤ 0: every planar return)
};

// The body motion during the sweep: T_ref_body(dt), the body pose at dt seconds after the reference time in the
// body frame at the reference time. Identity everywhere means no deskew.
using SweepMotion = std::function<Eigen::Isometry3d(double dt)>;

struct ScanFeatures {
  std::vector<Eigen::Vector3d> ground;   // body frame at the reference time
  std::vector<Eigen::Vector3d> surface;  // body frame at the reference time
  Eigen::Vector4d ground_plane = Eigen::Vector4d::Zero();  // n·x + d = 0 in the body frame, |n| = 1, n·z > 0
  bool has_ground_plane = false;
  std::size_t input_points = 0;     // points in the cloud
  std::size_t valid_points = 0;     // finite and within the range window, in the range image
  std::size_t ground_candidates = 0;
  std::size_t planar_candidates = 0;  // before downsampling
  std::string warning;  // why a part is missing ("no ground: ..."), empty when both sets are filled
};

// The paper's curvature of ring sample i from its 2n+1 neighbours' ranges r[i−n..i+n] (ranges.size() == 2n+1):
//   Δr = (r_{i+n} − r_{i−n}) / 2n,  c = a / ((2n−1) r_i) · Σ_{k=1}^{2n−1} (r_{i−n+k} − r_{i−n} − k·Δr)².
double paper_curvature(const std::vector<double>& ranges, double a);

// `scan_offset` is the cloud's stamp minus the reference time (s); a point's time is scan_offset + time_offset
// (0 when the cloud has no time, or for a non-finite offset); its body pose is motion(t), identity when motion is
// empty. Never throws on bad data: a scan with no ground or no planes says so in warning. Deterministic: the same
// input gives bit-identical output (PCL's RANSAC is seeded with a fixed 12345 and single-threaded).
ScanFeatures extract_features(const PointCloud& cloud, const Eigen::Isometry3d& T_body_sensor, double scan_offset,
                              const SweepMotion& motion, const ScanModel& model, const FeatureOptions& options);

}  // namespace lvio::lidar
