// Real IMU: the EuRoC V1_01 ADIS16448 samples, preintegrated over 0.5 s windows across the whole sequence with
// the ground-truth biases, against the ground-truth relative rotation, velocity change and position change.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "imu_samples.hpp"
#include "lvio/euroc/data_csv.hpp"
#include "lvio/euroc/ground_truth_states.hpp"
#include "lvio/so3.hpp"
#include "lvio_test/data.hpp"

namespace {
using namespace lvio;
using namespace lvio::imu;

// Bounds, about 1.6x the measured figures (README): worst window 0.176°, 0.052 m/s, 0.012 m; 95th percentile
// 0.112°, 0.038 m/s, 0.0096 m. The residual is the ground truth's own error: the mean gyro error over all windows
// is below 1e-5 rad/s, so what is left is Vicon attitude noise, and 0.02 m/s² of accelerometer bias or gravity.
constexpr double kMaxRotationDeg = 0.3;  // |Log(ΔR̂ᵀ ΔR_gt)|
constexpr double kMaxVelocity = 0.08;    // m/s, |Δv̂ − Δv_gt|
constexpr double kMaxPosition = 0.02;    // m,   |Δp̂ − Δp_gt|
constexpr double kP95RotationDeg = 0.2, kP95Velocity = 0.06, kP95Position = 0.015;

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

TEST(EurocPreintegration, ReproducesGroundTruthMotionOverHalfSecondWindows) {
  LVIO_REQUIRE_DATA("euroc_v101/mav0/imu0/data.csv");
  const std::string mav0 = test::data_path("euroc_v101/mav0");
  const auto imu = euroc::read_imu_csv(mav0 + "/imu0/data.csv");
  ASSERT_TRUE(imu.problems.empty()) << imu.problems.front();
  const auto gt = euroc::read_ground_truth_states(mav0 + "/state_groundtruth_estimate0/data.csv");
  std::deque<StampedSample> samples;
  for (const auto& r : imu.rows) samples.push_back({r.stamp, r.sample.accel, r.sample.gyro});  // body = IMU

  const Eigen::Vector3d g(0, 0, -9.81);  // EuRoC's Vicon world frame has z up
  const NoiseDensities noise{2.0e-3, 1.6968e-4, 3.0e-3, 1.9393e-5};  // imu0/sensor.yaml
  const Timestamp window = from_seconds(0.5);
  std::vector<double> rot_deg, dv, dp;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    // Next ground-truth state 0.5 s later (the file is at 20 Hz), non-overlapping windows.
    const auto j = std::find_if(gt.begin() + static_cast<std::ptrdiff_t>(i), gt.end(),
                                [&](const auto& s) { return s.stamp >= gt[i].stamp + window; });
    if (j == gt.end()) break;
    const auto& a = gt[i];
    const auto& b = *j;
    const auto pre = preintegrate(samples, a.stamp, b.stamp, a.accel_bias, a.gyro_bias, noise);
    ASSERT_TRUE(pre) << "IMU covers the ground truth";
    const double T = pre->sum_dt();
    const Eigen::Matrix3d Ri = a.T_world_sensor.rotation(), Rj = b.T_world_sensor.rotation();
    const Eigen::Quaterniond dR_gt(Ri.transpose() * Rj);
    const Eigen::Vector3d dv_gt = Ri.transpose() * (b.velocity - a.velocity - g * T);
    const Eigen::Vector3d dp_gt =
        Ri.transpose() * (b.T_world_sensor.translation() - a.T_world_sensor.translation() - a.velocity * T -
                          0.5 * g * T * T);
    rot_deg.push_back(rotation_log(Eigen::Quaterniond(pre->delta_q().conjugate() * dR_gt)).norm() * 180 / M_PI);
    dv.push_back((pre->delta_v() - dv_gt).norm());
    dp.push_back((pre->delta_p() - dp_gt).norm());
    i = static_cast<std::size_t>(j - gt.begin()) - 1;
  }
  ASSERT_GT(rot_deg.size(), 250u) << "0.5 s windows over the 145 s sequence";
  std::printf("[figures] %zu windows of 0.5 s: rotation median %.4f p95 %.4f max %.4f deg; velocity median %.4f "
              "p95 %.4f max %.4f m/s; position median %.5f p95 %.5f max %.5f m\n",
              rot_deg.size(), percentile(rot_deg, 0.5), percentile(rot_deg, 0.95), percentile(rot_deg, 1.0),
              percentile(dv, 0.5), percentile(dv, 0.95), percentile(dv, 1.0), percentile(dp, 0.5),
              percentile(dp, 0.95), percentile(dp, 1.0));
  EXPECT_LT(percentile(rot_deg, 1.0), kMaxRotationDeg);
  EXPECT_LT(percentile(dv, 1.0), kMaxVelocity);
  EXPECT_LT(percentile(dp, 1.0), kMaxPosition);
  EXPECT_LT(percentile(rot_deg, 0.95), kP95RotationDeg);
  EXPECT_LT(percentile(dv, 0.95), kP95Velocity);
  EXPECT_LT(percentile(dp, 0.95), kP95Position);
}

}  // namespace
