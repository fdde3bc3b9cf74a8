#include "fix_screening.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <vector>

namespace lvio::gps {

bool RecentFixes::agrees(const EnuFix& fix, const Eigen::Vector3d& velocity_enu, double velocity_sigma,
                         double chi2) const {
  std::size_t compared = 0, agreeing = 0;
  for (const EnuFix& r : fixes_) {
    const double dt = to_seconds(fix.stamp - r.stamp);
    if (dt <= 0 || dt > kSpan) continue;
    const Eigen::Vector3d e = fix.enu - r.enu - velocity_enu * dt;
    const double sv = velocity_sigma * dt;
    const Eigen::Matrix3d S = fix.cov + r.cov + sv * sv * Eigen::Matrix3d::Identity();
    ++compared;
    agreeing += e.dot(S.ldlt().solve(e)) <= chi2 ? 1 : 0;
  }
  return compared < 2 || 2 * agreeing >= compared;  // one other fix cannot say which of the two is wrong
}

std::optional<Eigen::Vector3d> RecentFixes::velocity() const {
  std::vector<double> axis[3];
  for (std::size_t i = 0; i < fixes_.size(); ++i)
    for (std::size_t j = i + 1; j < fixes_.size(); ++j) {
      const double dt = to_seconds(fixes_[j].stamp - fixes_[i].stamp);
      if (dt < kBaseline) continue;
      const Eigen::Vector3d v = (fixes_[j].enu - fixes_[i].enu) / dt;
      for (int k = 0; k < 3; ++k) axis[k].push_back(v[k]);
    }
  if (axis[0].size() < kPairs) return std::nullopt;
  Eigen::Vector3d median;
  for (int k = 0; k < 3; ++k) {
    auto mid = axis[k].begin() + static_cast<std::ptrdiff_t>(axis[k].size() / 2);
    std::nth_element(axis[k].begin(), mid, axis[k].end());
    median[k] = *mid;
  }
  return median;
}

void RecentFixes::remember(const EnuFix& fix) {
  fixes_.push_back(fix);
  while (!fixes_.empty() && to_seconds(fix.stamp - fixes_.front().stamp) > kSpan) fixes_.pop_front();
}

std::optional<bool> RejectionShare::decide(bool rejected) {
  outcomes_.push_back(rejected);
  rejected_ += rejected ? 1 : 0;
  if (outcomes_.size() > kWindow) {
    rejected_ -= outcomes_.front() ? 1 : 0;
    outcomes_.pop_front();
  }
  if (outcomes_.size() < kWindow) return std::nullopt;
  return static_cast<double>(rejected_) > kShare * static_cast<double>(kWindow);
}

}  // namespace lvio::gps
