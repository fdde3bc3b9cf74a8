#pragma once
// The stereo plugin's state machine: per frame, KLT tracking seeded by the predicted pose and PnP verification;
// per keyframe, ORB features, left-right triangulation, descriptor re-finding and the visual factors in the core
// graph; after each solve, the map refreshed from the graph and outlier observations dropped.
#include <deque>
#include <functional>
#include <optional>

#include "camera_model.hpp"
#include "feature_extractor.hpp"
#include "klt_tracker.hpp"
#include "landmark_map.hpp"
#include "lidar_depth.hpp"
#include "lvio/plugin.hpp"
#include "lvio/pose_history.hpp"
#include "pose_verifier.hpp"
#include "stereo_matcher.hpp"

namespace lvio::stereo {

struct OdometryOptions {
  KltOptions klt;
  OrbOptions orb;
  StereoOptions stereo;
  PnpOptions pnp;
  int min_tracked = 20;              // points; at or below this tracking is lost
  int keyframe_min_inliers = 120;    // points
  double keyframe_max_interval = 1;  // s
  double sigma_px = 1.0;             // px, standard deviation of a visual measurement
  double min_feature_distance = 12;  // px between a new feature and any tracked point
  double refind_radius = 15;         // px around a landmark's projection
  int refind_max_hamming = 50;       // bits
  double refind_ratio = 0.8;
  double relocalize_radius = 80;     // px around a landmark's projection into a restart's predicted pose
  double max_frame_gap = 2.0;        // s without images after which KLT's templates are too old: restart
  double max_residual_px = 3.0;      // px, observations worse than this after a solve are dropped
  bool right_factors = true;         // right-camera factors at observing keyframes
  // px: a stereo match with less disparity gives no depth, only a bearing (its landmark's depth then comes from
  // the views of other keyframes, or a lidar return). A disparity bias of a few tenths of a pixel, as KITTI's
  // matches show against the Velodyne, is a depth error of bias/disparity: the far points' depths would bias the
  // scale the most, while their bearings still hold the rotation. 0: every match gives depth.
  double bearing_only_disparity = 8;
  int grid_rows = 4, grid_cols = 12;
  // With a lidar: new landmarks take their depth from the sweep where its returns surround them (lidar_depth.hpp).
  bool lidar_depth = false;
  LidarDepthOptions lidar;
  // When an image was exposed: at its stamp, or at the stamp of the sweep that triggered it (KITTI's cameras fire
  // as the Velodyne faces forward, and their images are stamped 17 ms later).
  enum class Exposure { Stamp, LidarTrigger } exposure = Exposure::Stamp;
};

class StereoOdometry {
 public:
  StereoOdometry(PluginContext& ctx, const StereoRig& rig, OdometryOptions o);
  void on_frame(Timestamp stamp, const cv::Mat& left, const cv::Mat& right);
  void on_optimized(const GraphSnapshot& solved);
  // The lidar's sweeps, for lidar_depth; T_body_lidar from the lidar channel's calibration.
  void use_lidar(const Eigen::Isometry3d& T_body_lidar);
  void on_scan(Timestamp stamp, const PointCloud& cloud);

  // For tests and diagnostics.
  std::size_t tracked() const { return tracks_.size(); }
  std::size_t landmarks() const { return map_.size(); }
  int last_inliers() const { return last_inliers_; }
  bool lost() const { return !initialized_; }

 private:
  struct Track {
    LandmarkId landmark;
    cv::Point2f pixel;
  };
  struct NewPoint {
    cv::Point2f pixel;
    StereoMatch match;
    cv::Mat descriptor;
  };

  // stereo_odometry.cpp: the per-frame path.
  Eigen::Isometry3d predict(Timestamp stamp, bool* from_predictor) const;
  void track(const Pyramid& pyramid, const Eigen::Isometry3d& T_world_body_pred);
  // PnP RANSAC of landmarks seen at pixels, from the predicted pose (verify: the tracks; relocalize: matches).
  std::optional<PnpResult> pnp(const std::vector<Track>& seen, const Eigen::Isometry3d& T_world_body_pred);
  std::optional<Eigen::Isometry3d> verify(const Eigen::Isometry3d& T_world_body_pred);
  void remember(Timestamp stamp, const Eigen::Isometry3d& T_world_body);
  void lose_tracking(Timestamp stamp, const char* why);
  void report_texture(Timestamp stamp);  // the texture_poor episodes

  // keyframe.cpp: new keyframes and their factors.
  // A restart's pose may be corrected by relocalization: `T_world_body` is in-out.
  bool make_keyframe(Timestamp stamp, Eigen::Isometry3d& T_world_body, const Pyramid& left_pyr, const cv::Mat& left,
                     const cv::Mat& right, bool restart);
  std::vector<NewPoint> new_points(const Features& f, const std::vector<bool>& used, const Pyramid& left_pyr,
                                   const Pyramid& right_pyr);
  // Keypoint index -> landmark, for landmarks of the local map that KLT does not track, matched by descriptor within
  // `radius` px of their projection.
  using MapMatches = std::vector<std::pair<std::size_t, LandmarkId>>;
  MapMatches refind(const Features& f, const Eigen::Isometry3d& T_world_body, double radius);
  // relocalization.cpp: a restart's pose against the map, when the map shares the predictor's frame.
  struct Relocalized {
    Eigen::Isometry3d T_world_body;
    MapMatches matches;
  };
  std::optional<Relocalized> relocalize(const Features& f, const Eigen::Isometry3d& T_world_body_pred);

  void observe(Landmark& l, KeyframeId kf, const cv::Point2f& pixel, const std::optional<StereoMatch>& stereo,
               Transaction& tx);
  LandmarkId add_landmark(KeyframeId kf, const Eigen::Isometry3d& T_world_body, const NewPoint& p);
  bool gives_depth(const StereoMatch& m) const;  // its disparity is at least bearing_only_disparity

  // landmark_depths.cpp: lidar depths for a keyframe's new landmarks, taken at the next keyframe, when every sweep
  // around the first has come (a sweep stamped with its image may come after it).
  void await_lidar_depths(KeyframeId kf, Timestamp stamp, const Eigen::Isometry3d& T_world_body,
                          const std::vector<NewPoint>& points, const std::vector<LandmarkId>& ids);
  void attach_lidar_depths();
  struct PendingDepths {
    KeyframeId keyframe = 0;
    Timestamp stamp = 0;
    Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();  // the body's last frame-to-frame motion there,
    double span = 1;                                          // over this many s
    std::vector<std::pair<LandmarkId, NewPoint>> points;
  };
  KeyframeState initial_state(Timestamp stamp, const Eigen::Isometry3d& T_world_body) const;

  // window.cpp: keeping the graph bounded and the map in step with it.
  void prune(Transaction& tx);
  void refresh_from(const GraphSnapshot& solved, Transaction& tx);
  void reject_outliers(const GraphSnapshot& solved, Transaction& tx);
  void remove_landmark(LandmarkId id, Transaction& tx);
  void drop_dead_tracks();

  PluginContext& ctx_;
  StereoRig rig_;
  OdometryOptions o_;
  KltTracker klt_;
  FeatureExtractor orb_;
  StereoMatcher stereo_;
  PoseVerifier pnp_;
  LandmarkMap map_;
  std::optional<SweepBuffer> sweeps_;  // lidar_depth
  std::optional<PendingDepths> pending_depths_;
  std::vector<Track> tracks_;
  Pyramid previous_;
  PoseHistory history_;               // the last two reported poses: constant velocity and keyframe velocity
  std::deque<KeyframeId> keyframes_;  // this plugin's keyframes, oldest first
  Timestamp last_keyframe_stamp_ = 0;
  Eigen::Isometry3d last_keyframe_pose_ = Eigen::Isometry3d::Identity();  // as of the last solve this plugin saw
  bool initialized_ = false;
  bool predictor_active_ = false;  // another plugin (the IMU) predicted this frame's pose
  int last_inliers_ = 0;
  static constexpr std::size_t kTypicalKeyframes = 30;
  std::deque<int> recent_tracked_;  // points tracked after each of the last kTypicalKeyframes keyframes
};

}  // namespace lvio::stereo
