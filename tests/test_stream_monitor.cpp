#include <gtest/gtest.h>

#include "stream_monitor.hpp"

namespace {
using lvio::StreamMonitor;
constexpr lvio::Timestamp ms = 1'000'000;

TEST(StreamMonitor, RejectsBackInTimeAndDuplicates) {
  StreamMonitor m(1.0);
  EXPECT_EQ(m.observe("imu", 10 * ms), StreamMonitor::Verdict::Accept);
  EXPECT_EQ(m.observe("imu", 20 * ms), StreamMonitor::Verdict::Accept);
  EXPECT_EQ(m.observe("imu", 15 * ms), StreamMonitor::Verdict::BackInTime);
  EXPECT_EQ(m.observe("imu", 20 * ms), StreamMonitor::Verdict::Duplicate);
  EXPECT_EQ(m.observe("imu", 30 * ms), StreamMonitor::Verdict::Accept);
  EXPECT_EQ(m.observe("cam", 5 * ms), StreamMonitor::Verdict::Accept) << "channels are independent";
}

TEST(StreamMonitor, SilenceIsReportedOnceAndResumptionNoticed) {
  StreamMonitor m(1.0);
  for (int i = 0; i <= 10; ++i) m.observe("gps", i * 100 * ms);  // 10 Hz up to t = 1 s
  EXPECT_TRUE(m.newly_silent(1900 * ms).empty());                // 0.9 s quiet: under the 1 s timeout
  EXPECT_EQ(m.newly_silent(2100 * ms), std::vector<std::string>{"gps"});
  EXPECT_TRUE(m.newly_silent(3000 * ms).empty()) << "reported once per silence";
  m.observe("gps", 3100 * ms);
  EXPECT_TRUE(m.resumed("gps"));
  m.observe("gps", 3200 * ms);
  EXPECT_FALSE(m.resumed("gps"));
}

TEST(StreamMonitor, SlowChannelsGetFivePeriods) {
  StreamMonitor m(1.0);
  for (int i = 0; i <= 5; ++i) m.observe("fix", i * 1000 * ms);  // 1 Hz
  EXPECT_TRUE(m.newly_silent(9000 * ms).empty());                // 4 s: under 5 periods
  EXPECT_EQ(m.newly_silent(10500 * ms).size(), 1u);
}

}  // namespace
