#pragma once
// Sub-pixel left-to-right correspondence on a rectified pair by zero-mean normalized cross-correlation (ZNCC): the
// left patch around a feature against the right image along its row, one row up and down for the pair's vertical
// misalignment (up to 0.6 px on KITTI's right side), then a parabola through the correlation around its peak, at
// 1 px and again at 0.25 px spacing (the finer fit leaves less of the parabola's pull towards whole pixels). The
// seed is the pyramidal KLT match, the least accurate of the matchers measured for disparity: ZNCC is
// insensitive to the gain and offset differences between the two cameras, which bias LK's brightness constancy.
#include <opencv2/core.hpp>
#include <optional>

namespace lvio::stereo {

struct RefineOptions {
  int half_window = 5;     // px: 11 × 11 patches
  int search = 2;          // px either side of the seed along the row
  double min_score = 0.7;  // ZNCC of the best match; lower is no match (occlusion, repeated texture)
};

class DisparityRefiner {
 public:
  explicit DisparityRefiner(RefineOptions o = {}) : o_(o) {}
  // The right-image position of `left_px`, refined from `seed`; nullopt when the peak is on the search border, in
  // a row or a column (the seed was off), or weaker than min_score. Both images 8-bit grey, rectified.
  std::optional<cv::Point2f> refine(const cv::Mat& left, const cv::Mat& right, cv::Point2f left_px,
                                    cv::Point2f seed) const;

 private:
  RefineOptions o_;
};

}  // namespace lvio::stereo
