#pragma once
// Two checks on the stream of fixes that need no estimate of their own: whether a fix agrees with the fixes just
// before it, and how many of the recent fixes were rejected.
#include <Eigen/Core>
#include <cstddef>
#include <deque>
#include <optional>

#include "spike_filter.hpp"

namespace lvio::gps {

// The fixes of the last kSpan. Used for fixes taken without the innovation gate (at the start, after a reset): a
// fix must agree with at least half of them, moved by a velocity, when there are two or more. Multipath jumps are
// independent, so an outlier agrees with none of them and a good fix with all the good ones, whatever the
// estimate's position is worth just then.
class RecentFixes {
 public:
  static constexpr double kSpan = 3.0;      // s: 30 fixes at 10 Hz, 3 at 1 Hz
  static constexpr double kBaseline = 1.0;  // s: the shortest time between two fixes that give a velocity
  static constexpr std::size_t kPairs = 10;  // pairs for velocity(): 1.5 s of fixes at 10 Hz, never at 1 Hz
  // The χ² test of the gate, the velocity's uncertainty growing by `velocity_sigma` (m/s) per second apart.
  bool agrees(const EnuFix& fix, const Eigen::Vector3d& velocity_enu, double velocity_sigma, double chi2) const;
  // The fixes' own velocity: per axis, the median over the pairs of fixes at least kBaseline apart; empty with
  // fewer than kPairs pairs. A pair holding an outlier gives a wild velocity, and with one fix in five an outlier
  // most pairs hold none, so the median is a good pair's. It needs no estimate: after a blackout the estimate's
  // velocity is the dead reckoning's.
  std::optional<Eigen::Vector3d> velocity() const;
  void remember(const EnuFix& fix);

 private:
  std::deque<EnuFix> fixes_;
};

// The share of fixes rejected among the last kWindow decided; above kShare the fixes and the estimate disagree
// more than the fixes' covariance allows: heavy multipath, or an estimate that drifted while the fixes were away.
// One in ten is five times the simulator's default multipath rate and a hundred times the gate's own false
// rejections (p = 0.001).
class RejectionShare {
 public:
  static constexpr std::size_t kWindow = 50;
  static constexpr double kShare = 0.1;
  // Nothing until kWindow fixes are decided; then whether the share is above kShare.
  std::optional<bool> decide(bool rejected);
  std::size_t rejected() const { return rejected_; }

 private:
  std::deque<bool> outcomes_;  // true: rejected
  std::size_t rejected_ = 0;
};

}  // namespace lvio::gps
