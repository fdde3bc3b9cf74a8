// The initialization on synthetic IMU data from known trajectories: standstill and motion succeed and recover
// gravity, biases and velocities; unexciting motion is rejected with a reason (the plugin retries); IMU samples
// that disagree with the poses are rejected.
#include <gtest/gtest.h>

#include <deque>

#include "synthetic_imu.hpp"

namespace {
using namespace lvio;
using namespace lvio::imu;
using lvio::imu::test::SyntheticMotion;

constexpr double kKeyframeDt = 0.1;  // s, 10 keyframes over 0.9 s
const NoiseDensities kNoise{0.002, 0.0002, 0.001, 1e-4};  // EuRoC-grade (ADIS16448) densities

InitResult run(const SyntheticMotion& m, double t0 = 0.3, int keyframes = 10) {
  const auto s = m.samples(t0 - 0.05, t0 + kKeyframeDt * keyframes, 11);
  const std::deque<StampedSample> samples(s.begin(), s.end());
  std::vector<InitKeyframe> kfs;
  std::vector<Preintegration> pre;
  for (int k = 0; k < keyframes; ++k) {
    kfs.push_back(m.keyframe(t0 + k * kKeyframeDt));
    if (k > 0) {
      auto p = preintegrate(samples, kfs[k - 1].stamp, kfs[k].stamp, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                            kNoise);
      EXPECT_TRUE(p);
      pre.push_back(std::move(*p));
    }
  }
  return initialize(kfs, std::move(pre), InitSettings{});
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
}

SyntheticMotion base() {
  SyntheticMotion m;
  // World = the first keyframe's body frame, so gravity is tilted there, not −z.
  m.g = 9.81007 * Eigen::Vector3d(0.25, -0.3, -1).normalized();
  m.R0 = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  m.ba = Eigen::Vector3d(0.04, -0.03, 0.05);
  m.bg = Eigen::Vector3d(0.004, -0.006, 0.003);
  m.acc_n = kNoise.acc_n;
  m.gyr_n = kNoise.gyr_n;
  return m;
}

TEST(Initializer, SucceedsAtStandstill) {
  const SyntheticMotion m = base();
  const InitResult r = run(m);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_TRUE(r.standstill);
  const double g_err = angle_deg(r.gravity, m.g);
  std::printf("[figures] standstill: gravity %.3f deg, |v| max %.4f m/s, gyro bias error %.5f rad/s\n", g_err,
              std::max_element(r.velocities.begin(), r.velocities.end(),
                               [](const auto& a, const auto& b) { return a.norm() < b.norm(); })->norm(),
              (r.gyro_biases.back() - m.bg).norm());
  // The accelerometer bias and a gravity tilt are one at standstill: the prior splits them, so the direction is
  // good to about |b_a|/g (0.4°) and the specific force they sum to is exact.
  EXPECT_LT(g_err, 0.5);
  for (const auto& v : r.velocities) EXPECT_LT(v.norm(), 0.01);
  EXPECT_LT((r.gyro_biases.back() - m.bg).norm(), 1.5e-3) << "gyro bias is observable at rest";
  const Eigen::Vector3d f_est = m.R0.conjugate() * (-r.gravity) + r.accel_biases.back();
  const Eigen::Vector3d f_true = m.R0.conjugate() * (-m.g) + m.ba;
  EXPECT_LT((f_est - f_true).norm(), 0.01);
}

TEST(Initializer, SucceedsInMotionAndRecoversGravityBiasesAndVelocities) {
  SyntheticMotion m = base();
  m.A = Eigen::Vector3d(0.6, 0.4, 0.2);
  m.w = Eigen::Vector3d(3.1, 2.3, 4.0);
  m.v0 = Eigen::Vector3d(0.5, 0, 0);
  m.a = Eigen::Vector3d(0.5, 0.4, 0.7);
  m.u = Eigen::Vector3d(2.7, 3.3, 1.9);
  const InitResult r = run(m);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_FALSE(r.standstill);
  const double g_err = angle_deg(r.gravity, m.g);
  double v_err = 0;
  for (int k = 0; k < 10; ++k) v_err = std::max(v_err, (r.velocities[k] - m.velocity(0.3 + k * kKeyframeDt)).norm());
  const double ba_err = (r.accel_biases.back() - m.ba).norm(), bg_err = (r.gyro_biases.back() - m.bg).norm();
  std::printf("[figures] motion: excitation %.2f m/s², gravity %.3f deg, velocity max %.4f m/s, accel bias %.4f "
              "m/s², gyro bias %.5f rad/s\n",
              r.excitation, g_err, v_err, ba_err, bg_err);
  // Measured 0.058°, 0.0005 m/s, 0.011 m/s², 0.0006 rad/s; rotation separates the bias from the tilt.
  EXPECT_LT(g_err, 0.15);
  EXPECT_LT(v_err, 0.005);
  EXPECT_LT(ba_err, 0.03);
  EXPECT_LT(bg_err, 1.5e-3);
}

TEST(Initializer, RejectsUnexcitingMotionWithAReason) {
  SyntheticMotion m = base();
  m.v0 = Eigen::Vector3d(1.0, 0.2, 0);  // constant velocity, constant attitude: nothing separates b_a from tilt
  const InitResult r = run(m);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.standstill);
  EXPECT_NE(r.reason.find("not exciting"), std::string::npos) << r.reason;
}

TEST(Initializer, RejectsImuThatDisagreesWithTheVisionPoses) {
  SyntheticMotion m = base();
  m.A = Eigen::Vector3d(0.6, 0.4, 0.2);
  m.w = Eigen::Vector3d(3.1, 2.3, 4.0);
  m.a = Eigen::Vector3d(0.5, 0.4, 0.7);
  // The poses come from a different motion (twice the amplitude): no gravity and biases explain both.
  SyntheticMotion poses = m;
  poses.A *= 2;
  const auto s = m.samples(0.25, 1.3, 5);
  const std::deque<StampedSample> samples(s.begin(), s.end());
  std::vector<InitKeyframe> kfs;
  std::vector<Preintegration> pre;
  for (int k = 0; k < 10; ++k) {
    kfs.push_back(poses.keyframe(0.3 + k * kKeyframeDt));
    if (k > 0) pre.push_back(*preintegrate(samples, kfs[k - 1].stamp, kfs[k].stamp, Eigen::Vector3d::Zero(),
                                              Eigen::Vector3d::Zero(), kNoise));
  }
  const InitResult r = initialize(kfs, std::move(pre), InitSettings{});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("disagree"), std::string::npos) << r.reason;
}

}  // namespace
