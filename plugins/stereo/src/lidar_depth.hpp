#pragma once
// Depth of image features from a lidar sweep, as LIMO (Graeter et al. 2018) does: the returns around a feature's
// ray are split into foreground and background, a plane is fitted to the foreground, and the depth is where the ray
// meets that plane. On KITTI a return's range is good to about 2 cm where stereo's depth at 20 m is good to about
// 30 cm (0.3 px of disparity), so these depths carry the scale that far stereo points cannot.
//
// Free of the framework: a sweep goes in as points in the body frame with their times, the motion during the sweep
// as a function, and the camera as the stereo rig's left camera.
#include <Eigen/Geometry>
#include <cmath>
#include <deque>
#include <functional>
#include <optional>
#include <vector>

#include "camera_model.hpp"
#include "lvio/measurement.hpp"

namespace lvio::stereo {

struct LidarDepthOptions {
  // Returns within this many pixels of the feature, either side. An HDL-64's rings are about 5 px apart at KITTI's
  // focal length, and its returns along a ring 1-2 px: the window reaches the two rings above and below.
  int half_width = 4;
  int half_height = 8;
  // Sorted by depth, a step to the next return deeper than this share separates two surfaces. ORB features sit on
  // corners, and a corner's window often holds the wall behind it, or a pole in front.
  double depth_step = 0.05;
  double range_sigma = 0.02;  // m, the lidar's range noise (HDL-64: under 2 cm)
};

struct DepthSample {
  double depth = 0;  // m along the camera's z axis
  double sigma = 0;  // m, of that depth
};

// The returns that may fall into the camera's view, held in the body frame with their measurement times, until a
// keyframe asks for depths.
class SweepBuffer {
 public:
  SweepBuffer(const Camera& camera, const Eigen::Isometry3d& T_body_camera, const Eigen::Isometry3d& T_body_lidar);
  // `cloud`'s points with their time offsets (0 where it has none) after `stamp`.
  void add(Timestamp stamp, const PointCloud& cloud);
  struct Sweep {
    Timestamp stamp = 0;
    std::vector<Eigen::Vector3f> body;  // m, the body frame at each return's own time
    std::vector<float> time;            // s after `stamp`
  };
  // The sweep whose stamp is nearest to t, within `max_gap` s; nullptr when none is.
  const Sweep* nearest(Timestamp t, double max_gap) const;
  void drop_before(Timestamp t);  // the sweeps no keyframe will ask for

 private:
  const Camera& camera_;
  Eigen::Isometry3d T_camera_body_;
  Eigen::Isometry3d T_body_lidar_;
  std::deque<Sweep> sweeps_;
};

// One sweep seen from the camera at one moment: each return is moved to the camera's pose at that moment by the
// body's motion and kept in a z-buffer, the nearest return per pixel.
class SweepDepth {
 public:
  // T_exposure_body(dt): the body's pose dt s after the exposure, in the body frame at the exposure.
  using Motion = std::function<Eigen::Isometry3d(double dt)>;
  SweepDepth(const SweepBuffer::Sweep& sweep, double exposure_after_stamp, const Motion& motion, const Camera& camera,
             const Eigen::Isometry3d& T_body_camera, LidarDepthOptions o = {});
  // The depth of the feature at a (distorted) pixel whose undistorted normalized coordinates are `normalized`, on
  // the nearest surface within [z_lo, z_hi] m (another sensor's depth and its uncertainty: the stereo match's);
  // nullopt where no surface there surrounds the ray.
  std::optional<DepthSample> at(const Eigen::Vector2d& pixel, const Eigen::Vector2d& normalized, double z_lo = 0,
                                double z_hi = INFINITY) const;
  // The same, for a stereo match of `stereo_depth` m on a rig of focal length × baseline `fb` (px·m): the surface
  // must be the one the match saw, within a pixel of its disparity. Otherwise a pole in front of the feature, or
  // the wall behind its corner, would give it a depth it does not have.
  std::optional<DepthSample> at_stereo(const Eigen::Vector2d& pixel, const Eigen::Vector2d& normalized,
                                       double stereo_depth, double fb) const;
  std::size_t returns() const { return points_.size(); }

 private:
  const Camera* camera_;
  LidarDepthOptions o_;
  std::vector<Eigen::Vector3f> points_;  // the camera frame at the exposure
  std::vector<int> zbuffer_;             // per pixel, the index of its nearest return, -1 where none
};

}  // namespace lvio::stereo
