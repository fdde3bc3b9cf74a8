// The checks on the stream of fixes: agreement with the recent fixes, and the share of rejections.
#include <gtest/gtest.h>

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
