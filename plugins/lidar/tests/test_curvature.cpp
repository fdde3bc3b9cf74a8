// The paper's curvature on hand-made range profiles.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "scan_features.hpp"

namespace lvio::lidar {
namespace {

TEST(PaperCurvature, MatchesAHandComputation) {
  // n = 2, a = 10, r = (4, 5, 7, 6, 8), r_i = 7:
  //   Δr = (8 − 4) / 4 = 1
  //   k = 1: 5 − 4 − 1 = 0;  k = 2: 7 − 4 − 2 = 1;  k = 3: 6 − 4 − 3 = −1;  Σ = 0 + 1 + 1 = 2
  //   c = 10 / ((2·2 − 1) · 7) · 2 = 20 / 21
  EXPECT_DOUBLE_EQ(paper_curvature({4, 5, 7, 6, 8}, 10), 20.0 / 21.0);
  // n = 1: r = (10, 11, 10): Δr = 0, Σ = 1, c = a / (1 · 11).
  EXPECT_DOUBLE_EQ(paper_curvature({10, 11, 10}, 10), 10.0 / 11.0);
}

TEST(PaperCurvature, StraightProfileIsExactlyZero) {
  std::vector<double> r;
  for (int k = 0; k <= 10; ++k) r.push_back(4 + 0.25 * k);  // binary-exact, so 0 means 0
  EXPECT_EQ(paper_curvature(r, 10), 0.0);
  std::vector<double> falling;
  for (int k = 0; k <= 10; ++k) falling.push_back(20 - 0.7 * k);
  EXPECT_NEAR(paper_curvature(falling, 10), 0.0, 1e-12);
}

TEST(PaperCurvature, ThePrintedSignWouldNotZeroAStraightProfile) {
  // The paper prints Δr = (r_{i−n} − r_{i+n}) / 2n. On the same straight profile that formula scores far above
  // the planar threshold, so the header's chord slope (r_{i+n} − r_{i−n}) / 2n is the one that makes sense.
  std::vector<double> r;
  for (int k = 0; k <= 10; ++k) r.push_back(4 + 0.25 * k);
  const int n = 5;
  const double printed_slope = (r[0] - r[2 * n]) / (2.0 * n);
  double sum = 0;
  for (int k = 1; k <= 2 * n - 1; ++k) sum += std::pow(r[k] - r[0] - k * printed_slope, 2);
  const double printed = 10 / ((2 * n - 1) * r[n]) * sum;  // 10 / (9 · 5.25) · 0.25 · Σk² = 15.08
  EXPECT_NEAR(printed, 10 / (9 * 5.25) * 0.25 * 285, 1e-9);
  EXPECT_GT(printed, 1.0);
  EXPECT_EQ(paper_curvature(r, 10), 0.0);
}

TEST(PaperCurvature, SharpCornerIsAboveThreshold) {
  // V profile, n = 5: Δr = 0, deviations 1 2 3 4 5 4 3 2 1, Σ = 85, c = 10 / (9 · 15) · 85 = 6.30.
  const double c = paper_curvature({10, 11, 12, 13, 14, 15, 14, 13, 12, 11, 10}, 10);
  EXPECT_NEAR(c, 850.0 / 135.0, 1e-12);
  EXPECT_GT(c, FeatureOptions{}.planar_threshold);
}

TEST(PaperCurvature, PaperConstantsAcceptAGentleCorner) {
  // Characterisation, not a wish: a 90° box edge facing the lidar at 7 m, 0.2° per column, has range steps of
  // about 2.5 cm on either side (r_k = 7 + 0.025·|k|): Σ = 0.025² · 85, c = 10 / (9 · 7) · 0.053 = 0.0084, far
  // below the paper's threshold of 1. With a = 10 and c < 1 only metre-scale deviations from the chord over the
  // 11 returns are rejected (Σ < 0.9·r_i m²); the occlusion-edge test in surface_features does the rest.
  std::vector<double> r;
  for (int k = -5; k <= 5; ++k) r.push_back(7 + 0.025 * std::abs(k));
  const double c = paper_curvature(r, 10);
  EXPECT_NEAR(c, 10 / (9 * 7.0) * 0.025 * 0.025 * 85, 1e-12);
  EXPECT_LT(c, FeatureOptions{}.planar_threshold);
}

TEST(PaperCurvature, MalformedWindowsGiveNaN) {
  EXPECT_TRUE(std::isnan(paper_curvature({}, 10)));
  EXPECT_TRUE(std::isnan(paper_curvature({1, 2}, 10)));
  EXPECT_TRUE(std::isnan(paper_curvature({1, 2, 3, 4}, 10)));
  EXPECT_TRUE(std::isnan(paper_curvature({1, 0, 3}, 10)));  // r_i = 0: no return
  EXPECT_FALSE(paper_curvature({1, std::nan(""), 3}, 10) < 1.0);
}

}  // namespace
}  // namespace lvio::lidar
