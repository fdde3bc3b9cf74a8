// Keyframe creation: new ORB features, their left-right triangulation, re-finding lost landmarks by descriptor,
// and the visual factors that tie this keyframe to the landmarks it sees.
#include <opencv2/imgproc.hpp>
#include <unordered_set>

#include "feature_grid.hpp"
#include "stereo_odometry.hpp"

namespace lvio::stereo {

KeyframeState StereoOdometry::initial_state(Timestamp stamp, const Eigen::Isometry3d& T_world_body) const {
  KeyframeState s;
  s.stamp = stamp;
  s.set_pose(T_world_body);
  if (!history_.empty()) {  // from the frame before this one
    const StampedPose a = history_.last();
    const double dt = to_seconds(stamp - a.stamp);
    if (dt > 0) s.velocity = (T_world_body.translation() - a.pose.translation()) / dt;
  }
  // The IMU plugin owns the biases; a new keyframe starts from the newest estimate.
  if (const auto latest = ctx_.graph().latest_keyframe()) {
    s.accel_bias = latest->accel_bias;
    s.gyro_bias = latest->gyro_bias;
  }
  return s;
}

StereoOdometry::MapMatches StereoOdometry::refind(const Features& f, const Eigen::Isometry3d& T_world_body,
                                                  double radius) {
  ScopedTimer t(ctx_.diagnostics(), "refind");
  std::unordered_set<LandmarkId> tracked;
  for (const Track& tr : tracks_) tracked.insert(tr.landmark);
  const Eigen::Isometry3d T_cam_world = (T_world_body * rig_.T_body_left).inverse();
  const double r2 = radius * radius;
  // Per keypoint, the best landmark claiming it and that claim's distance.
  std::vector<std::pair<int, LandmarkId>> claim(f.keypoints.size(), {256, 0});
  for (auto& [id, l] : map_.all()) {
    if (tracked.count(id) || l.descriptor.empty()) continue;
    const auto p = rig_.left.project(T_cam_world * l.world);
    if (!p || !rig_.left.in_image(*p)) continue;
    int best = 256, second = 256;
    std::size_t best_k = 0;
    for (std::size_t k = 0; k < f.keypoints.size(); ++k) {
      const double dx = f.keypoints[k].pt.x - p->x(), dy = f.keypoints[k].pt.y - p->y();
      if (dx * dx + dy * dy > r2) continue;
      const int d = static_cast<int>(cv::norm(l.descriptor, f.descriptors.row(static_cast<int>(k)), cv::NORM_HAMMING));
      if (d < best) {
        second = best;
        best = d;
        best_k = k;
      } else if (d < second) {
        second = d;
      }
    }
    if (best >= o_.refind_max_hamming || best >= o_.refind_ratio * second) continue;
    if (best < claim[best_k].first) claim[best_k] = {best, id};
  }
  MapMatches out;
  for (std::size_t k = 0; k < claim.size(); ++k)
    if (claim[k].second != 0) out.emplace_back(k, claim[k].second);
  return out;
}

std::vector<StereoOdometry::NewPoint> StereoOdometry::new_points(const Features& f, const std::vector<bool>& used,
                                                                 const Pyramid& left_pyr, const Pyramid& right_pyr) {
  ScopedTimer t(ctx_.diagnostics(), "triangulate");
  std::vector<cv::Point2f> pixels;
  std::vector<std::size_t> index;
  for (std::size_t k = 0; k < f.keypoints.size(); ++k) {
    if (used[k]) continue;
    pixels.push_back(f.keypoints[k].pt);
    index.push_back(k);
  }
  const auto matches = stereo_.match(left_pyr, right_pyr, pixels);
  std::vector<NewPoint> out;
  for (std::size_t i = 0; i < matches.size(); ++i)
    if (matches[i]) out.push_back({pixels[i], *matches[i], f.descriptors.row(static_cast<int>(index[i])).clone()});
  return out;
}

void StereoOdometry::observe(Landmark& l, KeyframeId kf, const cv::Point2f& pixel,
                             const std::optional<StereoMatch>& stereo, Transaction& tx) {
  if (l.variable == 0) {
    l.variable = tx.add_variable("stereo.inverse_depth", {l.inverse_depth});
    if (l.host_factor)
      l.observations.push_back(
          {l.host, tx.add_factor("visual", l.host_factor, {VariableRef::variable(l.variable)}), true});
    if (l.depth_prior) l.depth_factor = tx.add_factor("lidar_depth", l.depth_prior, {VariableRef::variable(l.variable)});
  }
  const std::vector<VariableRef> refs = {
      VariableRef::keyframe(l.host, StateBlock::Rotation), VariableRef::keyframe(l.host, StateBlock::Position),
      VariableRef::keyframe(kf, StateBlock::Rotation), VariableRef::keyframe(kf, StateBlock::Position),
      VariableRef::variable(l.variable)};
  const Eigen::Vector2d measured = rig_.left.ideal_pixel(rig_.left.unproject({pixel.x, pixel.y}));
  auto left = std::make_shared<ReprojectionFactor>(l.bearing, measured, rig_.left.k(), rig_.T_body_left,
                                                   rig_.T_body_left, o_.sigma_px);
  l.observations.push_back({kf, tx.add_factor("visual", left, refs), false});
  if (stereo && o_.right_factors && gives_depth(*stereo)) {
    auto right = std::make_shared<ReprojectionFactor>(l.bearing, stereo->right_pixel, rig_.right.k(), rig_.T_body_left,
                                                      rig_.T_body_right(), o_.sigma_px);
    l.observations.push_back({kf, tx.add_factor("visual", right, refs), false});
  }
  l.last_keyframe = kf;
  l.last_pixel = pixel;
}

bool StereoOdometry::gives_depth(const StereoMatch& m) const {
  return rig_.left.k().fx * rig_.baseline() >= o_.bearing_only_disparity * m.depth;
}

LandmarkId StereoOdometry::add_landmark(KeyframeId kf, const Eigen::Isometry3d& T_world_body, const NewPoint& p) {
  Landmark l;
  l.host = kf;
  l.bearing = Eigen::Vector3d(p.match.left_normalized.x(), p.match.left_normalized.y(), 1.0);
  auto host = std::make_shared<HostStereoFactor>(l.bearing, p.match.right_pixel, rig_.right.k(),
                                                 rig_.T_left_right.inverse(), o_.sigma_px);
  // Until a second keyframe sees it, the frames track against this depth: the one its first solve will give. A
  // bearing-only landmark starts there too, but its solves take the depth from the other views.
  l.inverse_depth = best_fit_inverse_depth(*host, 1.0 / p.match.depth);
  if (gives_depth(p.match)) l.host_factor = std::move(host);
  l.world = LandmarkMap::world_point(l, T_world_body, rig_.T_body_left);
  l.descriptor = p.descriptor;
  l.last_keyframe = kf;
  l.last_pixel = p.pixel;
  tracks_.push_back({map_.add(std::move(l)), p.pixel});
  return tracks_.back().landmark;
}

bool StereoOdometry::make_keyframe(Timestamp stamp, Eigen::Isometry3d& T_world_body, const Pyramid& left_pyr,
                                   const cv::Mat& left, const cv::Mat& right, bool restart) {
  ScopedTimer t(ctx_.diagnostics(), "keyframe");
  const Pyramid right_pyr = klt_.pyramid(right);
  cv::Mat mask(left.size(), CV_8U, cv::Scalar(255));
  for (const Track& tr : tracks_)
    cv::circle(mask, tr.pixel, static_cast<int>(o_.min_feature_distance), cv::Scalar(0), -1);
  // New features, landmarks re-found among them, and the rest triangulated. A restart needs them before its
  // keyframe exists (relocalization sets its pose, and without enough new points there is no keyframe).
  Features f;
  MapMatches refound;
  std::vector<NewPoint> fresh;
  auto find_features = [&] {
    {
      ScopedTimer to(ctx_.diagnostics(), "orb");
      f = orb_.extract(left, mask);
    }
    // A restart with a predictor is still in the map's frame: relocalize against it. Without one, the map's frame
    // is lost and the restart is a new segment.
    if (!restart) {
      refound = refind(f, T_world_body, o_.refind_radius);
    } else if (predictor_active_) {
      if (auto r = relocalize(f, T_world_body)) {
        T_world_body = r->T_world_body;
        refound = std::move(r->matches);
      }
    }
    ctx_.diagnostics().count("refound", static_cast<std::int64_t>(refound.size()));
    std::vector<bool> used(f.keypoints.size(), false);
    for (const auto& [k, id] : refound) used[k] = true;
    fresh = new_points(f, used, left_pyr, right_pyr);
  };
  if (restart) {
    find_features();
    if (static_cast<int>(fresh.size()) <= o_.min_tracked) {
      ctx_.diagnostics().count("restart_failed");
      return false;
    }
  }
  // Tracked landmarks seen by the right camera too: a second ray per keyframe is what keeps scale from drifting.
  std::vector<std::optional<StereoMatch>> tracked_stereo(tracks_.size());
  if (o_.right_factors && !tracks_.empty()) {
    ScopedTimer ts(ctx_.diagnostics(), "stereo_tracked");
    const Eigen::Isometry3d T_cam_world = (T_world_body * rig_.T_body_left).inverse();
    std::vector<cv::Point2f> pixels;
    std::vector<double> depths;
    for (const Track& tr : tracks_) {
      pixels.push_back(tr.pixel);
      depths.push_back((T_cam_world * map_.find(tr.landmark)->world).z());
    }
    tracked_stereo = stereo_.match(left_pyr, right_pyr, pixels, depths);
  }

  // The sweeps around the last keyframe are in now: its new landmarks take their lidar depths before any of them
  // enters the graph.
  attach_lidar_depths();

  // The keyframe with the observations of its tracked landmarks goes first, so that its solve can start while the
  // new features are found (a threaded run's solve overlaps them; an inline one runs after this task, with both).
  Transaction tx = ctx_.transaction();
  const KeyframeId kf = tx.add_keyframe(initial_state(stamp, T_world_body));
  // A restart with nothing to tie it to the earlier keyframes (no IMU prediction) would leave the new segment
  // free to float; holding its first keyframe fixes that gauge at the predicted pose.
  if (restart && !predictor_active_ && !keyframes_.empty()) {
    tx.set_constant(VariableRef::keyframe(kf, StateBlock::Rotation), true);
    tx.set_constant(VariableRef::keyframe(kf, StateBlock::Position), true);
  }
  const KeyframeId previous_kf = keyframes_.empty() ? 0 : keyframes_.back();
  keyframes_.push_back(kf);
  last_keyframe_stamp_ = stamp;
  last_keyframe_pose_ = T_world_body;
  history_.reanchor(kf, T_world_body);

  std::vector<FlowMatch> flows;
  auto note_flow = [&](const Landmark& l, const cv::Point2f& now) {
    if (previous_kf != 0 && l.last_keyframe == previous_kf) flows.push_back({now, l.last_pixel});
  };
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    Landmark* l = map_.find(tracks_[i].landmark);
    note_flow(*l, tracks_[i].pixel);
    observe(*l, kf, tracks_[i].pixel, tracked_stereo[i], tx);
  }

  // Then the re-found landmarks' observations, the new landmarks (in the map; they enter the graph with their
  // next keyframe) and the landmarks leaving the window. A restart's keyframe waits for its relocalized
  // observations, which are all that ties it to the map.
  Transaction rest = ctx_.transaction();
  Transaction& tail = restart ? tx : rest;
  if (!restart) {
    ctx_.submit(tx);
    find_features();
  }
  for (const auto& [k, id] : refound) {
    Landmark* l = map_.find(id);
    note_flow(*l, f.keypoints[k].pt);
    observe(*l, kf, f.keypoints[k].pt, std::nullopt, tail);
    tracks_.push_back({id, f.keypoints[k].pt});
  }
  std::vector<LandmarkId> created;
  for (const NewPoint& p : fresh) created.push_back(add_landmark(kf, T_world_body, p));
  if (sweeps_) await_lidar_depths(kf, stamp, T_world_body, fresh, created);
  ctx_.diagnostics().count("landmarks_created", static_cast<std::int64_t>(fresh.size()));
  ctx_.diagnostics().count("keyframes");
  prune(tail);
  ctx_.submit(tail);

  auto grid = make_feature_grid(kf, o_.grid_rows, o_.grid_cols, left.cols, left.rows, flows);
  auto m = std::make_shared<Measurement>();
  m->stamp = stamp;
  m->channel = ctx_.channel("feature_grid");
  m->payload = CustomData{kFeatureGridType, std::move(grid)};
  ctx_.publish(std::move(m));
  return true;
}

}  // namespace lvio::stereo
