#pragma once
// ORB features spread over the image: detection per grid cell so that texture-rich regions (trees, the road
// edge) do not take the whole budget, with FAST's threshold lowered in cells that come up short.
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <vector>

namespace lvio::stereo {

struct OrbOptions {
  int features = 500;
  int levels = 4;
  double scale = 1.2;
  int fast_threshold = 14;
  int fast_threshold_min = 7;  // used in cells where the main threshold finds too little
  int cell_rows = 4, cell_cols = 8;  // bucketing grid: each cell keeps at most features / cells
};

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // one 32-byte row per keypoint
};

class FeatureExtractor {
 public:
  explicit FeatureExtractor(OrbOptions o = {});
  // `mask`: 0 where no new feature is wanted (around points already tracked); may be empty.
  Features extract(const cv::Mat& image, const cv::Mat& mask = {}) const;

 private:
  OrbOptions o_;
  cv::Ptr<cv::ORB> orb_, orb_low_;
};

}  // namespace lvio::stereo
