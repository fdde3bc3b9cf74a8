#pragma once
// Pyramidal Lucas-Kanade with a forward-backward check, frame to frame and left to right. Pyramids are built once
// per image and reused: the current frame's pyramid is the next frame's previous one.
#include <opencv2/core.hpp>
#include <vector>

namespace lvio::stereo {

struct KltOptions {
  int window = 21;          // px, square search window per pyramid level
  int levels = 3;           // pyramid levels above the full image
  int iterations = 30;      // LK iterations per level
  double back_check = 0.5;  // px, largest forward-backward round-trip error kept
};

using Pyramid = std::vector<cv::Mat>;

class KltTracker {
 public:
  explicit KltTracker(KltOptions o = {}) : o_(o) {}
  Pyramid pyramid(const cv::Mat& image) const;
  // Tracks `from` (in `a`) into `b`. `to` holds the initial guesses on input (seeds) and the result on output;
  // `ok[i]` says whether point i passed the forward pass, the image bounds and the back check.
  void track(const Pyramid& a, const Pyramid& b, const std::vector<cv::Point2f>& from, std::vector<cv::Point2f>& to,
             std::vector<unsigned char>& ok) const;
  const KltOptions& options() const { return o_; }

 private:
  KltOptions o_;
};

}  // namespace lvio::stereo
