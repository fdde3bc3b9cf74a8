// The checks on the stream of fixes: agreement with the recent fixes, and the share of rejections.
#include <gtest/gtest.h>

#include <cmath>

#include "fix_screening.hpp"

namespace lvio::gps {
namespace {

EnuFix fix_at(double t, const Eigen::Vector3d& p) {
  EnuFix f;
  f.stamp = from_seconds(100 + t);
  f.enu = p;
  return f;  // 1 m² per axis
}

TEST(RecentFixes, AnOutlierDisagreesAndAGoodFixAgreesEvenAfterOne) {
  RecentFixes recent;
  const Eigen::Vector3d v(10, 0, 0);
  EXPECT_TRUE(recent.agrees(fix_at(0, {0, 0, 0}), v, 3.0, 16.27)) << "nothing to compare with";
  for (int i = 0; i < 10; ++i) recent.remember(fix_at(0.1 * i, v * 0.1 * i));
  EXPECT_TRUE(recent.agrees(fix_at(1.0, {10, 0, 0}), v, 3.0, 16.27));
  EXPECT_FALSE(recent.agrees(fix_at(1.0, {10, 15, 0}), v, 3.0, 16.27)) << "a 15 m multipath jump";
  recent.remember(fix_at(1.0, {10, 15, 0}));
  EXPECT_TRUE(recent.agrees(fix_at(1.1, {11, 0, 0}), v, 3.0, 16.27)) << "one outlier among ten is outvoted";
  // Fixes older than the span are forgotten: after a blackout there is nothing to disagree with.
  recent.remember(fix_at(60, {600, 40, 0}));
  EXPECT_TRUE(recent.agrees(fix_at(60.1, {200, 0, 0}), v, 3.0, 16.27)) << "a single other fix cannot decide";
}

TEST(RecentFixes, TheirOwnVelocityIsAGoodPairsWithOneFixInFiveAnOutlier) {
  RecentFixes recent;
  const Eigen::Vector3d v(8, -3, 0);
  // Fixes 0.11 s apart: those ten or more apart are 1.1 s or more, nine apart 0.99 s.
  for (int i = 0; i < 13; ++i) recent.remember(fix_at(0.11 * i, v * 0.11 * i));
  EXPECT_FALSE(recent.velocity()) << "six pairs a second or more apart, fewer than kPairs";
  recent.remember(fix_at(0.11 * 13, v * 0.11 * 13));  // four more
  ASSERT_TRUE(recent.velocity());
  EXPECT_LT((*recent.velocity() - v).norm(), 1e-9);

  // 30 fixes over 3 s, every fifth 20 m off in a direction of its own: the median pair is a good one.
  RecentFixes noisy;
  for (int i = 0; i < 30; ++i) {
    Eigen::Vector3d p = v * 0.1 * i;
    if (i % 5 == 2) p += 20.0 * Eigen::Vector3d(std::cos(i), std::sin(i), 0.3);
    noisy.remember(fix_at(0.1 * i, p));
  }
  ASSERT_TRUE(noisy.velocity());
  EXPECT_LT((*noisy.velocity() - v).norm(), 1.0) << noisy.velocity()->transpose();
  // A mean over the same pairs is pulled by the outliers.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (int i = 0; i < 30; ++i)
    for (int j = i + 10; j < 30; ++j) {
      auto at = [&](int k) {
        Eigen::Vector3d p = v * 0.1 * k;
        if (k % 5 == 2) p += 20.0 * Eigen::Vector3d(std::cos(k), std::sin(k), 0.3);
        return p;
      };
      mean += (at(j) - at(i)) / (0.1 * (j - i));
      ++n;
    }
  EXPECT_GT((mean / n - v).norm(), 2.0 * (*noisy.velocity() - v).norm());
}

TEST(RejectionShare, DecidesOnceTheWindowIsFullAndAboveATenth) {
  RejectionShare share;
  for (std::size_t i = 0; i + 1 < RejectionShare::kWindow; ++i) EXPECT_FALSE(share.decide(i % 10 == 5).has_value());
  EXPECT_EQ(share.decide(false), false) << "5 of 50";
  EXPECT_EQ(share.decide(true), true) << "6 of 50";
  for (std::size_t i = 0; i < RejectionShare::kWindow; ++i) share.decide(false);
  EXPECT_EQ(share.rejected(), 0u);
  EXPECT_EQ(share.decide(false), false);
}

}  // namespace
}  // namespace lvio::gps
