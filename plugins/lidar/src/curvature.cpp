#include "curvature.hpp"

#include <limits>

#include "scan_features.hpp"

namespace lvio::lidar {

double paper_curvature(const double* r, int n, double a) {
  if (n < 1 || !(r[n] > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double ri = r[n];
  // The chord's slope from r_{i−n} to r_{i+n}. The paper prints it as (r_{i−n} − r_{i+n}) / 2n; with that sign a
  // straight profile (a plane seen along the ring, to first order) would score (2kΔr)², not 0.
  const double slope = (r[2 * n] - r[0]) / (2.0 * n);
  double sum = 0;
  for (int k = 1; k <= 2 * n - 1; ++k) {
    const double deviation = r[k] - r[0] - k * slope;
    sum += deviation * deviation;
  }
  // Dividing by r_i: the same plane gives larger range steps far away and at grazing angles.
  return a / ((2 * n - 1) * ri) * sum;
}

double paper_curvature(const std::vector<double>& ranges, double a) {
  // Not 2n+1 values with n ≥ 1: no curvature rather than an exception (callers classify NaN as not planar).
  if (ranges.size() < 3 || ranges.size() % 2 == 0) return std::numeric_limits<double>::quiet_NaN();
  return paper_curvature(ranges.data(), static_cast<int>(ranges.size() / 2), a);
}

}  // namespace lvio::lidar
