#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include "lvio/kitti_raw/kitti_raw_source.hpp"
#include "lvio_test/data.hpp"
#include "lvio_test/source_harness.hpp"
#include "camera_model.hpp"
#include "feature_extractor.hpp"
#include "stereo_matcher.hpp"
using namespace lvio; using namespace lvio::stereo;
TEST(Debug, Stereo) {
  lvio::test::SourceHarness sh;
  kitti_raw::KittiRawSource source;
  sh.configure(source, kitti_raw::KittiRawSource::spec(), "{path: '" + lvio::test::data_path("kitti_raw/2011_09_26/2011_09_26_drive_0013_sync") + "'}");
  auto cal = source.calibration().channels.at("stereo");
  StereoRig rig = StereoRig::from(cal);
  std::cout << "T_lr " << rig.T_left_right.matrix() << "\nK " << rig.left.k().fx << " " << rig.left.k().cx << " " << rig.right.k().cx << " w " << rig.left.width() << "\n";
  auto m = source.next(); while (m->channel != "stereo") m = source.next();
  const auto& p = std::get<StereoImages>(m->payload);
  cv::Mat L(p.left.height, p.left.width, CV_8U, const_cast<uint8_t*>(p.left.pixels.data()));
  cv::Mat R(p.right.height, p.right.width, CV_8U, const_cast<uint8_t*>(p.right.pixels.data()));
  FeatureExtractor fe; auto f = fe.extract(L);
  KltTracker klt; StereoOptions so; so.max_depth_baselines = 1000; StereoMatcher sm(rig, klt, so);
  std::vector<cv::Point2f> px; for (auto& k : f.keypoints) px.push_back(k.pt);
  auto pl = klt.pyramid(L), pr = klt.pyramid(R);
  std::vector<cv::Point2f> seeds = px; std::vector<unsigned char> ok;
  klt.track(pl, pr, px, seeds, ok);
  int nok = 0; for (auto o : ok) nok += o;
  auto res = sm.match(pl, pr, px);
  int n = 0, far = 0; for (auto& r : res) if (r) { ++n; if (r->depth > 27) ++far; }
  std::cout << "kps " << px.size() << " klt ok (seed same px) " << nok << " matched " << n << " far>27m " << far << "\n";
  int dy = 0; for (size_t i = 0; i < px.size(); ++i) if (ok[i] && std::abs(seeds[i].y - px[i].y) > 1.5) ++dy;
  std::cout << "row err >1.5: " << dy << "\n";
}
