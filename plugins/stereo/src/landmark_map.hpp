#pragma once
// The local map: landmarks as inverse depth along a bearing in their host keyframe's left camera, the factors
// that observe them, and the descriptor used to re-find them when KLT has lost them.

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <unordered_map>
#include <vector>

#include "lvio/factor_graph.hpp"
#include "depth_prior_factor.hpp"
#include "reprojection_factor.hpp"

namespace lvio::stereo {

using LandmarkId = std::uint64_t;

struct Observation {
  KeyframeId keyframe = 0;
  FactorId factor = 0;
  bool host_stereo = false;  // the host's own right camera: a factor on the inverse depth only
};

struct Landmark {
  // A landmark enters the graph with its first observation from a keyframe other than its host: seen by its host
  // alone it constrains no pose, and a window holds thousands of such landmarks.
  VariableId variable = 0;                             // 0: not in the graph yet
  std::shared_ptr<HostStereoFactor> host_factor;        // its host's right-camera match, added with the variable
  std::shared_ptr<InverseDepthPriorFactor> depth_prior;  // its lidar depth at the host, if it has one
  FactorId depth_factor = 0;                              // that factor in the graph, 0 when not (or rejected)
  KeyframeId host = 0;
  Eigen::Vector3d bearing = Eigen::Vector3d::UnitZ();  // (x, y, 1) in the host's left camera, undistorted
  double inverse_depth = 0;                            // 1/m, mirrors the graph variable
  Eigen::Vector3d world = Eigen::Vector3d::Zero();     // cached from the host pose and the inverse depth
  cv::Mat descriptor;                                  // ORB, from the keyframe that created it
  std::vector<Observation> observations;
  KeyframeId last_keyframe = 0;  // newest keyframe that observes it (left camera)
  cv::Point2f last_pixel;        // its distorted left pixel there, for the flow grid
};

class LandmarkMap {
 public:
  LandmarkId add(Landmark l) {
    const LandmarkId id = next_++;
    landmarks_.emplace(id, std::move(l));
    return id;
  }
  Landmark* find(LandmarkId id) {
    auto it = landmarks_.find(id);
    return it == landmarks_.end() ? nullptr : &it->second;
  }
  void erase(LandmarkId id) { landmarks_.erase(id); }
  std::unordered_map<LandmarkId, Landmark>& all() { return landmarks_; }
  std::size_t size() const { return landmarks_.size(); }

  // The world point from a host pose (T_world_body), the body-to-camera extrinsic and the inverse depth.
  static Eigen::Vector3d world_point(const Landmark& l, const Eigen::Isometry3d& T_world_body,
                                     const Eigen::Isometry3d& T_body_cam) {
    return T_world_body * (T_body_cam * (l.bearing / l.inverse_depth));
  }

 private:
  std::unordered_map<LandmarkId, Landmark> landmarks_;
  LandmarkId next_ = 1;
};

}  // namespace lvio::stereo
