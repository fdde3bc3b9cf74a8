// Frontend cost per frame on real KITTI-size images (drive_0013, 1242×375): frame-to-frame tracking (pyramid,
// seeded KLT with back check, PnP RANSAC + refinement) and keyframe processing (ORB, left-right KLT matching and
// triangulation) measured separately, single-threaded OpenCV unless --threads is given through LVIO_CV_THREADS.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "camera_model.hpp"
#include "feature_extractor.hpp"
#include "klt_tracker.hpp"
#include "lvio/kitti_raw/calibration.hpp"
#include "lvio/kitti_raw/drive.hpp"
#include "pose_verifier.hpp"
#include "stereo_matcher.hpp"

namespace {
using namespace lvio;
using namespace lvio::stereo;

std::string drive_dir() {
  const char* env = std::getenv("LVIO_DATA_DIR");
  const std::string root = env ? env : std::string(LVIO_SOURCE_DIR) + "/../shared/data";
  return root + "/kitti_raw/2011_09_26/2011_09_26_drive_0013_sync";
}

struct Frames {
  std::vector<cv::Mat> left, right;
  StereoRig rig;
  bool ok = false;
  Frames() {
    const std::string dir = drive_dir();
    if (!std::filesystem::exists(dir)) return;
    for (int i = 0; i < 20; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/data/%010d.png", i);
      left.push_back(cv::imread(dir + "/image_00" + name, cv::IMREAD_GRAYSCALE));
      right.push_back(cv::imread(dir + "/image_01" + name, cv::IMREAD_GRAYSCALE));
    }
    const auto raw = kitti_raw::read_calibration(kitti_raw::CalibFiles::in(dir + "/.."));
    rig = StereoRig::from(kitti_raw::make_calibration(raw, kitti_raw::Layout::Sync, 10).channels.at("stereo"));
    ok = !left[0].empty();
  }
};
const Frames& frames() {
  static const Frames f;
  return f;
}

void set_threads() {
  const char* t = std::getenv("LVIO_CV_THREADS");
  cv::setNumThreads(t ? std::atoi(t) : 1);
}

// Landmarks from frame 0's stereo pair, tracked into frame 1 and verified, as one non-keyframe frame costs.
void BM_TrackFrame(benchmark::State& state) {
  const Frames& f = frames();
  if (!f.ok) return state.SkipWithError("KITTI drive_0013 not found (set LVIO_DATA_DIR)");
  set_threads();
  const KltTracker klt;
  const StereoMatcher matcher(f.rig, klt);
  const FeatureExtractor orb;
  const PoseVerifier pnp;
  const Features feats = orb.extract(f.left[0]);
  std::vector<cv::Point2f> px;
  for (const auto& k : feats.keypoints) px.push_back(k.pt);
  const Pyramid p0 = klt.pyramid(f.left[0]);
  const auto matches = matcher.match(p0, klt.pyramid(f.right[0]), px);
  std::vector<cv::Point2f> from;
  std::vector<Eigen::Vector3d> world;
  for (std::size_t i = 0; i < matches.size(); ++i) {
    if (!matches[i]) continue;
    from.push_back(px[i]);
    world.push_back(Eigen::Vector3d(matches[i]->left_normalized.x(), matches[i]->left_normalized.y(), 1) *
                    matches[i]->depth);
  }
  std::size_t inliers = 0;
  for (auto _ : state) {
    const Pyramid p1 = klt.pyramid(f.left[1]);
    std::vector<cv::Point2f> to = from;
    std::vector<unsigned char> ok;
    klt.track(p0, p1, from, to, ok);
    std::vector<Eigen::Vector3d> w;
    std::vector<Eigen::Vector2d> u;
    for (std::size_t i = 0; i < to.size(); ++i) {
      if (!ok[i]) continue;
      w.push_back(world[i]);
      u.push_back(f.rig.left.ideal_pixel(f.rig.left.unproject({to[i].x, to[i].y})));
    }
    const auto r = pnp.solve(w, u, f.rig.left.k(), Eigen::Isometry3d::Identity());
    inliers = r ? static_cast<std::size_t>(r->inliers) : 0;
    benchmark::DoNotOptimize(inliers);
  }
  state.counters["points"] = static_cast<double>(from.size());
  state.counters["inliers"] = static_cast<double>(inliers);
}
BENCHMARK(BM_TrackFrame)->Unit(benchmark::kMillisecond);

// One keyframe's feature work: right pyramid, ORB over the grid, left-right KLT matching, triangulation.
void BM_KeyframeFeatures(benchmark::State& state) {
  const Frames& f = frames();
  if (!f.ok) return state.SkipWithError("KITTI drive_0013 not found (set LVIO_DATA_DIR)");
  set_threads();
  const KltTracker klt;
  const StereoMatcher matcher(f.rig, klt);
  const FeatureExtractor orb;
  std::size_t k = 0, matched = 0;
  const Pyramid left_pyr = klt.pyramid(f.left[0]);
  for (auto _ : state) {
    const std::size_t i = k++ % f.left.size();
    const Pyramid right_pyr = klt.pyramid(f.right[i]);
    const Features feats = orb.extract(f.left[i]);
    std::vector<cv::Point2f> px;
    for (const auto& kp : feats.keypoints) px.push_back(kp.pt);
    const auto matches = matcher.match(i == 0 ? left_pyr : klt.pyramid(f.left[i]), right_pyr, px);
    matched = static_cast<std::size_t>(std::count_if(matches.begin(), matches.end(), [](const auto& m) { return m.has_value(); }));
    benchmark::DoNotOptimize(matched);
  }
  state.counters["triangulated"] = static_cast<double>(matched);
}
BENCHMARK(BM_KeyframeFeatures)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
