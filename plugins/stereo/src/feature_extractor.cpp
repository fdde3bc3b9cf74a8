#include "feature_extractor.hpp"

#include <algorithm>

namespace lvio::stereo {

FeatureExtractor::FeatureExtractor(OrbOptions o) : o_(o) {
  // The detectors keep several times the budget so that each cell can take its strongest responses.
  orb_ = cv::ORB::create(o_.features * 4, static_cast<float>(o_.scale), o_.levels, 19, 0, 2, cv::ORB::HARRIS_SCORE,
                         31, o_.fast_threshold);
  orb_low_ = cv::ORB::create(o_.features * 4, static_cast<float>(o_.scale), o_.levels, 19, 0, 2,
                             cv::ORB::HARRIS_SCORE, 31, o_.fast_threshold_min);
}

Features FeatureExtractor::extract(const cv::Mat& image, const cv::Mat& mask) const {
  const int cells = o_.cell_rows * o_.cell_cols;
  const int per_cell = std::max(1, o_.features / cells);
  auto cell_of = [&](const cv::KeyPoint& k) {
    const int c = std::min(o_.cell_cols - 1, static_cast<int>(k.pt.x * o_.cell_cols / image.cols));
    const int r = std::min(o_.cell_rows - 1, static_cast<int>(k.pt.y * o_.cell_rows / image.rows));
    return r * o_.cell_cols + c;
  };
  auto bucket = [&](const std::vector<cv::KeyPoint>& kps) {
    std::vector<std::vector<cv::KeyPoint>> b(static_cast<std::size_t>(cells));
    for (const auto& k : kps) b[static_cast<std::size_t>(cell_of(k))].push_back(k);
    return b;
  };
  std::vector<cv::KeyPoint> strong;
  orb_->detect(image, strong, mask);
  auto buckets = bucket(strong);
  // Low-texture cells (sky, road) get the lower FAST threshold rather than being left empty.
  const bool short_cells = std::any_of(buckets.begin(), buckets.end(), [&](const auto& b) {
    return static_cast<int>(b.size()) < per_cell / 2;
  });
  if (short_cells) {
    std::vector<cv::KeyPoint> weak;
    orb_low_->detect(image, weak, mask);
    auto weak_buckets = bucket(weak);
    for (std::size_t i = 0; i < buckets.size(); ++i)
      if (static_cast<int>(buckets[i].size()) < per_cell / 2) buckets[i] = std::move(weak_buckets[i]);
  }
  // Each cell keeps its strongest `per_cell`; what textureless cells leave of the budget goes to the strongest
  // of the rest, wherever they are.
  std::vector<cv::KeyPoint> all, spare;
  for (auto& b : buckets) {
    std::sort(b.begin(), b.end(), [](const cv::KeyPoint& x, const cv::KeyPoint& y) { return x.response > y.response; });
    const std::size_t keep = std::min(b.size(), static_cast<std::size_t>(per_cell));
    all.insert(all.end(), b.begin(), b.begin() + static_cast<std::ptrdiff_t>(keep));
    spare.insert(spare.end(), b.begin() + static_cast<std::ptrdiff_t>(keep), b.end());
  }
  if (static_cast<int>(all.size()) < o_.features && !spare.empty()) {
    const std::size_t extra = std::min(spare.size(), static_cast<std::size_t>(o_.features) - all.size());
    std::nth_element(spare.begin(), spare.begin() + static_cast<std::ptrdiff_t>(extra - 1), spare.end(),
                     [](const cv::KeyPoint& x, const cv::KeyPoint& y) { return x.response > y.response; });
    all.insert(all.end(), spare.begin(), spare.begin() + static_cast<std::ptrdiff_t>(extra));
  }
  Features f;
  orb_->compute(image, all, f.descriptors);  // drops keypoints too close to the border for a descriptor
  f.keypoints = std::move(all);
  return f;
}

}  // namespace lvio::stereo
