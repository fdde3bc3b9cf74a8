#include "disparity_refiner.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace lvio::stereo {
namespace {

// Zero-mean, unit-norm copy of a patch; false if it has no texture.
bool normalize(cv::Mat& p) {
  p -= cv::mean(p)[0];
  const double n = cv::norm(p);
  if (n < 1e-6) return false;
  p /= n;
  return true;
}

// Vertex of the parabola through (-h, a), (0, b), (h, c), as an offset from 0; 0 when flat.
double vertex(double a, double b, double c, double h) {
  const double curvature = a - 2 * b + c;
  return curvature < 0 ? h * (a - c) / (2 * curvature) : 0.0;
}

}  // namespace

std::optional<cv::Point2f> DisparityRefiner::refine(const cv::Mat& left, const cv::Mat& right, cv::Point2f left_px,
                                                    cv::Point2f seed) const {
  const int side = 2 * o_.half_window + 1;
  const float margin = static_cast<float>(o_.half_window + o_.search + 2);
  const auto inside = [&](const cv::Mat& im, cv::Point2f p) {
    return p.x >= margin && p.y >= margin && p.x < im.cols - margin && p.y < im.rows - margin;
  };
  if (!inside(left, left_px) || !inside(right, seed)) return std::nullopt;
  cv::Mat templ;
  cv::getRectSubPix(left, {side, side}, left_px, templ, CV_32F);
  if (!normalize(templ)) return std::nullopt;
  const auto score = [&](float x, float y) {
    cv::Mat patch;
    cv::getRectSubPix(right, {side, side}, {x, y}, patch, CV_32F);
    return normalize(patch) ? patch.dot(templ) : -1.0;
  };
  // Whole-pixel search around the seed, rows -1..1.
  const int w = 2 * o_.search + 1;
  cv::Mat c(3, w, CV_64F);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -o_.search; dx <= o_.search; ++dx)
      c.at<double>(dy + 1, dx + o_.search) = score(seed.x + static_cast<float>(dx), seed.y + static_cast<float>(dy));
  cv::Point best;
  double peak = 0;
  cv::minMaxLoc(c, nullptr, &peak, nullptr, &best);
  if (peak < o_.min_score || best.x == 0 || best.x == w - 1 || best.y != 1) return std::nullopt;
  const auto at = [&](int row, int col) { return c.at<double>(row, col); };
  float x = seed.x + static_cast<float>(best.x - o_.search);
  float y = seed.y + static_cast<float>(best.y - 1);
  x += static_cast<float>(vertex(at(best.y, best.x - 1), peak, at(best.y, best.x + 1), 1.0));
  y += static_cast<float>(vertex(at(0, best.x), peak, at(2, best.x), 1.0));
  // Again at a quarter pixel around that, where the middle sample is the highest (else the first fit stands).
  constexpr float h = 0.25f;
  const auto finer = [&](double a, double mid, double c) {
    return mid >= std::max(a, c) ? static_cast<float>(std::clamp(vertex(a, mid, c, h), -double(h), double(h))) : 0.0f;
  };
  x += finer(score(x - h, y), score(x, y), score(x + h, y));
  y += finer(score(x, y - h), score(x, y), score(x, y + h));
  return cv::Point2f(x, y);
}

}  // namespace lvio::stereo
