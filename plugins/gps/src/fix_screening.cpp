#include "fix_screening.hpp"

#include <Eigen/Cholesky>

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
