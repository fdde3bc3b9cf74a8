// The stereo matcher's disparity on a simulated drive, where the geometry is exact, against the depth that the
// exact motion gives: a feature tracked by KLT into the left image two frames later is triangulated from the two
// left-camera rays and the ground-truth motion between them. No lidar projection and no calibration is involved
// beyond the simulator's own, so what remains is the matcher's error. On KITTI the Velodyne-based reference shows
// the disparity 0.2-0.3 px short; on the simulator the same projection is off by 0.1-0.25 px itself, which is why
// this test uses motion instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "feature_extractor.hpp"
#include "lvio/kitti_raw/kitti_raw_source.hpp"
#include "lvio_test/process.hpp"
#include "lvio_test/source_harness.hpp"
#include "lvio_test/temp_dir.hpp"
#include "plugin_harness.hpp"
#include "stereo_matcher.hpp"

namespace lvio::stereo::test {
namespace {

// fusion_sim's built-in loop needs no data from ../shared.
bool simulate(const std::string& out, int frames) {
  return lvio::test::run({FUSION_SIM_EXE, "--trajectory", "loop", "--frames", std::to_string(frames), "--without",
                          "lidar", "--quiet", "--out", out}) == 0;
}

cv::Mat grey(const Image& im) {
  return cv::Mat(im.height, im.width, CV_8UC1, const_cast<std::uint8_t*>(im.pixels.data())).clone();
}

// The depth along the left camera's z axis of the point seen along ray_a (z = 1) from camera a and along ray_b from
// camera b, where T_a_b takes b's coordinates into a's: the least-squares meeting point of the two rays.
double depth_from_motion(const Eigen::Vector3d& ray_a, const Eigen::Vector3d& ray_b, const Eigen::Isometry3d& T_a_b) {
  Eigen::Matrix<double, 3, 2> A;
  A << ray_a, -(T_a_b.linear() * ray_b);
  return (A.transpose() * A).ldlt().solve(A.transpose() * T_a_b.translation())[0];
}

TEST(SimulatedStereo, DisparityAgreesWithTheDepthOfTheExactMotion) {
  lvio::test::TempDir dir("lvio_sim_disparity");
  ASSERT_TRUE(simulate(dir.path(), 60)) << "fusion_sim failed";
  lvio::test::SourceHarness harness;
  kitti_raw::KittiRawSource source;
  harness.configure(source, kitti_raw::KittiRawSource::spec(),
                    "{path: '" + (dir / "2011_09_26/2011_09_26_drive_9001_extract").string() + "'}");
  const StereoRig rig = StereoRig::from(source.calibration().channels.at("stereo"));
  const double fb = rig.left.k().fx * rig.baseline();
  const KltTracker klt;
  const StereoMatcher matcher(rig, klt);
  const FeatureExtractor extractor;
  const std::vector<StampedPose> truth = source.ground_truth();
  struct Frame {
    Timestamp stamp;
    cv::Mat left, right;
  };
  std::vector<Frame> frames;
  while (auto m = source.next())
    if (const auto* pair = std::get_if<StereoImages>(&m->payload))
      frames.push_back({m->stamp, grey(pair->left), grey(pair->right)});

  constexpr std::size_t kGap = 2;  // frames: 0.2 s, about 2 m
  std::vector<double> left_half, right_half;  // px, stereo disparity - fb / depth from motion
  for (std::size_t k = 0; k + kGap < frames.size(); ++k) {
    const StampedPose *Pa = truth_at(truth, frames[k].stamp), *Pb = truth_at(truth, frames[k + kGap].stamp);
    ASSERT_TRUE(Pa && Pb) << "no ground-truth pose at a frame's stamp";
    const Eigen::Isometry3d T_a_b = (Pa->pose * rig.T_body_left).inverse() * (Pb->pose * rig.T_body_left);
    std::vector<cv::Point2f> px;
    for (const auto& kp : extractor.extract(frames[k].left).keypoints) px.push_back(kp.pt);
    const Pyramid a = klt.pyramid(frames[k].left), b = klt.pyramid(frames[k + kGap].left);
    const auto stereo = matcher.match(a, klt.pyramid(frames[k].right), px);
    std::vector<cv::Point2f> later = px;
    std::vector<unsigned char> tracked;
    klt.track(a, b, px, later, tracked);
    for (std::size_t i = 0; i < px.size(); ++i) {
      if (!tracked[i] || !stereo[i]) continue;
      const Eigen::Vector3d ray_a = rig.left.unproject({px[i].x, px[i].y}).homogeneous();
      const Eigen::Vector3d ray_b = rig.left.unproject({later[i].x, later[i].y}).homogeneous();
      const double z = depth_from_motion(ray_a, ray_b, T_a_b);
      // Enough parallax (1.7°) for the motion's depth to be sharper than the disparity's at 8-30 m.
      const double parallax = std::acos(std::clamp(ray_a.normalized().dot((T_a_b.linear() * ray_b).normalized()), -1.0, 1.0));
      if (!(z > 8 && z < 30) || parallax < 0.03) continue;
      (px[i].x < rig.left.width() / 2.0 ? left_half : right_half).push_back(fb / stereo[i]->depth - fb / z);
    }
  }
  ASSERT_GE(left_half.size(), 300u);
  ASSERT_GE(right_half.size(), 300u);
  const double l = median(left_half), r = median(right_half);
  std::printf("  stereo disparity - depth from the exact motion, median: left half %.3f px (%zu points), right half "
              "%.3f px (%zu)\n", l, left_half.size(), r, right_half.size());
  EXPECT_LT(std::abs(l), 0.05);
  EXPECT_LT(std::abs(r), 0.05);
}

}  // namespace
}  // namespace lvio::stereo::test
