#pragma once
// The stereo plugin under lvio_test's PluginHarness, and ground-truth helpers of the stereo tests.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "lvio_test/plugin_harness.hpp"
#include "stereo_plugin.hpp"

namespace lvio::stereo::test {

// The stereo plugin under the generic harness, named as in the configs.
class PluginHarness : public lvio::test::PluginHarness<StereoPlugin> {
 public:
  explicit PluginHarness(Calibration cal, SolverSettings settings = {})
      : lvio::test::PluginHarness<StereoPlugin>(std::move(cal), settings, "stereo") {}
};

// The upper median (the middle value, or the larger of the two middle ones); v must not be empty.
inline double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The ground-truth pose nearest a stamp, if one is within `tolerance_s`.
inline const StampedPose* truth_at(const std::vector<StampedPose>& truth, Timestamp stamp, double tolerance_s = 0.006) {
  const StampedPose* best = nullptr;
  for (const auto& p : truth)
    if (!best || std::llabs(p.stamp - stamp) < std::llabs(best->stamp - stamp)) best = &p;
  return best && std::llabs(best->stamp - stamp) <= from_seconds(tolerance_s) ? best : nullptr;
}

// Relative motion error between two stamps: translation (m) and rotation (deg), estimate against truth.
struct RelativeError {
  double translation = 0, rotation_deg = 0, truth_distance = 0;
};
inline RelativeError relative_error(const Eigen::Isometry3d& est_a, const Eigen::Isometry3d& est_b,
                                    const Eigen::Isometry3d& gt_a, const Eigen::Isometry3d& gt_b) {
  const Eigen::Isometry3d d_est = est_a.inverse() * est_b, d_gt = gt_a.inverse() * gt_b;
  const Eigen::Isometry3d e = d_gt.inverse() * d_est;
  return {e.translation().norm(), Eigen::AngleAxisd(e.rotation()).angle() * 180 / M_PI, d_gt.translation().norm()};
}

}  // namespace lvio::stereo::test
