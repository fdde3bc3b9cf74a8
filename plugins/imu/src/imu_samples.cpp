#include "imu_samples.hpp"

#include <algorithm>

namespace lvio::imu {

StampedSample interpolate(const StampedSample& a, const StampedSample& b, Timestamp t) {
  if (b.t == a.t) return a;
  const double s = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  return {t, a.acc + s * (b.acc - a.acc), a.gyr + s * (b.gyr - a.gyr)};
}

std::optional<Preintegration> preintegrate(const std::deque<StampedSample>& samples, Timestamp t0, Timestamp t1,
                                           const Eigen::Vector3d& ba, const Eigen::Vector3d& bg,
                                           const NoiseDensities& noise) {
  if (samples.empty() || t1 <= t0 || samples.front().t > t0 || samples.back().t < t1) return std::nullopt;
  const auto by_stamp = [](const StampedSample& s, Timestamp t) { return s.t < t; };
  // First sample at or after t0; the one before it (if t0 falls between) brackets the start.
  auto it = std::lower_bound(samples.begin(), samples.end(), t0, by_stamp);
  const StampedSample start = it->t == t0 ? *it : interpolate(*std::prev(it), *it, t0);
  Preintegration pre(start.acc, start.gyr, ba, bg, noise);
  Timestamp last = t0;
  for (; it != samples.end() && it->t < t1; ++it) {
    if (it->t <= last) continue;
    pre.push(to_seconds(it->t - last), it->acc, it->gyr);
    last = it->t;
  }
  const StampedSample end = it->t == t1 ? *it : interpolate(*std::prev(it), *it, t1);
  pre.push(to_seconds(t1 - last), end.acc, end.gyr);
  return pre;
}

}  // namespace lvio::imu
