// Degradation episodes: one warning when a condition starts and one with its span when it ends, however many
// updates it lasts; health follows.
#include <gtest/gtest.h>

#include "lvio/diagnostics.hpp"

namespace lvio {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

TEST(Diagnostics, AnEpisodeWarnsWhenItStartsAndWhenItEndsNotAtEveryUpdate) {
  TimingTable timings;
  WarningLog warnings;
  Diagnostics d("stereo", timings, warnings);
  d.episode("texture_poor", 1 * kS, false);
  EXPECT_TRUE(d.episodes().empty());
  for (int t = 2; t <= 6; ++t) d.episode("texture_poor", t * kS, true, "few points");
  EXPECT_EQ(d.health(), Health::Degraded);
  EXPECT_EQ(warnings.entries().at("stereo.texture_poor").count, 1);  // opened, not repeated
  d.episode("texture_poor", 7 * kS, false);
  d.episode("texture_poor", 9 * kS, false);
  d.episode("texture_poor", 10 * kS, true);  // a flicker: healthy for less than kEpisodeGap, the same episode
  d.episode("texture_poor", 14 * kS, false);
  EXPECT_EQ(d.health(), Health::Degraded);
  d.episode("texture_poor", 10 * kS + Diagnostics::kEpisodeGap, false);
  EXPECT_EQ(d.health(), Health::Ok);
  EXPECT_EQ(warnings.entries().at("stereo.texture_poor").count, 2);  // and closed
  d.episode("texture_poor", 20 * kS, true);  // a second episode
  const auto e = d.episodes();
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].first, 2 * kS);
  EXPECT_EQ(e[0].last, 10 * kS);
  EXPECT_EQ(e[0].updates, 6);
  EXPECT_EQ(e[0].detail, "few points");
  EXPECT_FALSE(e[0].open);
  EXPECT_TRUE(e[1].open);
  EXPECT_EQ(e[1].first, 20 * kS);
}

TEST(Diagnostics, ClosingAnEpisodeKeepsAnotherCausesDegradedHealth) {
  TimingTable timings;
  WarningLog warnings;
  Diagnostics d("imu", timings, warnings);
  d.episode("noisy", 1 * kS, true);
  d.set_health(Health::Degraded, "IMU interrupted");
  d.episode("noisy", 1 * kS + Diagnostics::kEpisodeGap, false);
  EXPECT_EQ(d.health(), Health::Degraded);
  EXPECT_EQ(d.health_reason(), "IMU interrupted");
}

}  // namespace
}  // namespace lvio
