#pragma once
// The lidar's part of the estimator: features from each scan, scan-to-map registration, and point-to-plane
// factors (families lidar_ground and lidar_surface) on the keyframes in the core's window. It attaches the scan
// centred on each keyframe another plugin makes, and can make keyframes itself (lidar alone, or a camera gone
// blind).
#include <deque>
#include <memory>
#include <optional>

#include "local_map.hpp"
#include "lvio/plugin.hpp"
#include "lvio/pose_history.hpp"
#include "scan_features.hpp"
#include "scan_registration.hpp"

namespace lvio::lidar {

struct OdometryOptions {
  ScanModel model;
  FeatureOptions features;
  RegistrationOptions registration;
  std::size_t map_keyframes = 3;    // lidar keyframes in the local map
  double ground_sigma = 0.05;       // m, point-to-plane noise of ground factors
  double surface_sigma = 0.05;      // m, of surface factors
  std::size_t max_ground_factors = 200;   // per keyframe, spread evenly over the matches
  std::size_t max_surface_factors = 600;  // per keyframe
  double min_degenerate_weight = 0.05;    // floor of a factor's weight along a degenerate direction
  // A corridor is reported (episode "degenerate") when the registrations fix one horizontal direction this many
  // times less precisely (standard deviation) than the other, for at least corridor_duration. Shorter stretches
  // are bridged by the motion prior or the IMU.
  double corridor_anisotropy = 4;
  double corridor_duration = 0.5;  // s
  double scan_tolerance = 0.05;     // s: a scan whose stamp is this close to a keyframe's is that keyframe's scan
  double scan_buffer = 1.0;         // s: scans kept for keyframes whose events come after them
  // never: only attach scans to other plugins' keyframes; always: a keyframe every keyframe_interval from the
  // first scan on (lidar alone, lidar + IMU); when_idle: only while the idle clock channel (the camera) has been
  // silent for keyframe_interval.
  enum class KeyframePolicy { Never, Always, WhenIdle } keyframes = KeyframePolicy::Never;
  double keyframe_interval = 0.5;   // s
  bool report_frames = false;       // one output pose per scan (lidar-only runs)
  bool deskew = true;
  Eigen::Vector3d body_up = Eigen::Vector3d::UnitZ();  // "up" in the body frame, for the ground (unit)
};

class LidarOdometry {
 public:
  LidarOdometry(PluginContext& ctx, const Eigen::Isometry3d& T_body_lidar, OdometryOptions options);
  void on_scan(Timestamp stamp, const PointCloud& cloud);
  void on_keyframe(const KeyframeEvent& ev);
  void on_clock(Timestamp stamp);  // when_idle: a message of the keyframe maker's input
  const LocalMap& map() const { return map_; }

 private:
  struct Scan {
    Timestamp stamp;
    std::shared_ptr<const PointCloud> cloud;
  };
  // `deskewed` (optional) says whether a sweep motion was known to undo.
  ScanFeatures features_of(const Scan& scan, Timestamp reference, bool* deskewed = nullptr);
  // The body motion over the sweep centred on `reference`; *predicted: from the shared pose prediction (the IMU).
  SweepMotion sweep_motion(Timestamp reference, bool* predicted = nullptr) const;
  std::optional<Eigen::Isometry3d> predict(Timestamp t) const;
  std::vector<Eigen::Isometry3d> map_poses() const;
  // Registers the scan of keyframe `id` (made by anyone) and adds its factors; then the scan joins the map.
  void attach(KeyframeId id, Timestamp stamp, const Scan& scan);
  void add_factors(KeyframeId id, Timestamp stamp, const RegistrationResult& reg, Transaction& tx);
  void answer_without_scan(KeyframeId id);
  void add_to_map(KeyframeId id, Timestamp stamp, const Scan& scan, const ScanFeatures& f, bool deskewed);
  void redeskew_map();
  void track(const Scan& scan);  // create_keyframes / report_frames: every scan
  void remember_pose(Timestamp t, const Eigen::Isometry3d& T);

  PluginContext& ctx_;
  Eigen::Isometry3d T_body_lidar_;
  OdometryOptions o_;
  LocalMap map_;
  std::deque<Scan> scans_;                 // recent scans not yet attached
  std::deque<KeyframeEvent> waiting_;      // keyframes whose scan has not arrived
  // The last two body poses this plugin estimated, for constant-velocity prediction and deskew without an IMU;
  // relative to the keyframe newest at the time, so they follow the window's corrections. Mutable: reading it
  // first brings it up to the graph's keyframes.
  mutable PoseHistory history_;
  std::optional<Timestamp> first_scan_;
  std::optional<Timestamp> anisotropic_since_;  // the first of the current run of corridor-like registrations
  std::optional<Timestamp> last_clock_;
  bool filling_in_ = false;  // when_idle: making keyframes while the idle clock is silent
  struct Undeskewed {
    KeyframeId id;
    Timestamp stamp;
    Scan scan;
  };
  std::vector<Undeskewed> undeskewed_;  // map keyframes extracted before any motion was known
};

}  // namespace lvio::lidar
