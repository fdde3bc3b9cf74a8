#include "klt_tracker.hpp"

#include <opencv2/video/tracking.hpp>

namespace lvio::stereo {

Pyramid KltTracker::pyramid(const cv::Mat& image) const {
  Pyramid p;
  cv::buildOpticalFlowPyramid(image, p, cv::Size(o_.window, o_.window), o_.levels);
  return p;
}

void KltTracker::track(const Pyramid& a, const Pyramid& b, const std::vector<cv::Point2f>& from,
                       std::vector<cv::Point2f>& to, std::vector<unsigned char>& ok) const {
  ok.assign(from.size(), 0);
  if (from.empty() || a.empty() || b.empty()) return;
  const cv::Size win(o_.window, o_.window);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, o_.iterations, 0.01);
  std::vector<float> err;
  std::vector<unsigned char> fwd, bwd;
  cv::calcOpticalFlowPyrLK(a, b, from, to, fwd, err, win, o_.levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  // The backward pass starts at the original points: a track whose round trip drifts has slid along an edge or
  // jumped to a look-alike.
  std::vector<cv::Point2f> back = from;
  cv::calcOpticalFlowPyrLK(b, a, to, back, bwd, err, win, o_.levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  const cv::Size size = b[0].size();
  const double max2 = o_.back_check * o_.back_check;
  for (std::size_t i = 0; i < from.size(); ++i) {
    const cv::Point2f d = back[i] - from[i];
    const bool inside = to[i].x >= 0 && to[i].y >= 0 && to[i].x < size.width - 1 && to[i].y < size.height - 1;
    ok[i] = fwd[i] && bwd[i] && inside && d.dot(d) <= max2;
  }
}

}  // namespace lvio::stereo
