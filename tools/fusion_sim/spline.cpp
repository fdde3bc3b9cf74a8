#include "spline.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lvio::sim {
namespace {

// Uniform cubic B-spline basis on a span, s in [0, 1), and its first two derivatives in s.
void basis(double s, int order, double b[4]) {
  const double s2 = s * s, s3 = s2 * s, m = 1.0 - s;
  if (order == 0) {
    b[0] = m * m * m / 6.0;
    b[1] = (3 * s3 - 6 * s2 + 4) / 6.0;
    b[2] = (-3 * s3 + 3 * s2 + 3 * s + 1) / 6.0;
    b[3] = s3 / 6.0;
  } else if (order == 1) {
    b[0] = -m * m / 2.0;
    b[1] = (3 * s2 - 4 * s) / 2.0;
    b[2] = (-3 * s2 + 2 * s + 1) / 2.0;
    b[3] = s2 / 2.0;
  } else {
    b[0] = m;
    b[1] = 3 * s - 2;
    b[2] = -3 * s + 1;
    b[3] = s;
  }
}

}  // namespace

SmoothingSpline::SmoothingSpline(double t0, double knot_spacing, std::vector<double> control)
    : t0_(t0), h_(knot_spacing), c_(std::move(control)) {
  if (c_.size() < 4 || !(h_ > 0)) throw std::invalid_argument("spline: need >= 4 control points and h > 0");
}

SmoothingSpline SmoothingSpline::fit(const std::vector<double>& t, const std::vector<double>& y, double h,
                                     double cutoff_hz) {
  if (t.size() != y.size() || t.size() < 4) throw std::invalid_argument("spline fit: need >= 4 samples");
  if (!(h > 0) || !(cutoff_hz > 0)) throw std::invalid_argument("spline fit: knot spacing and cutoff must be > 0");
  const double t0 = t.front();
  const double span = t.back() - t0;
  if (!(span > 0)) throw std::invalid_argument("spline fit: times must increase");
  const int spans = std::max(1, static_cast<int>(std::ceil(span / h - 1e-9)));
  const int n = spans + 3;
  const double fs = static_cast<double>(t.size() - 1) / span;
  const double lambda = fs / std::pow(2.0 * M_PI * cutoff_hz, 6);
  const double pen = lambda / std::pow(h, 5);

  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(16 * t.size() + 16 * static_cast<std::size_t>(n) + static_cast<std::size_t>(n));
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double u = (t[k] - t0) / h;
    const int i = std::clamp(static_cast<int>(std::floor(u)), 0, spans - 1);
    double b[4];
    basis(u - i, 0, b);
    for (int a = 0; a < 4; ++a) {
      rhs[i + a] += b[a] * y[k];
      for (int c = 0; c < 4; ++c) trip.emplace_back(i + a, i + c, b[a] * b[c]);
    }
  }
  const double d3[4] = {-1, 3, -3, 1};
  for (int i = 0; i + 3 < n; ++i)
    for (int a = 0; a < 4; ++a)
      for (int c = 0; c < 4; ++c) trip.emplace_back(i + a, i + c, pen * d3[a] * d3[c]);
  // A tiny ridge keeps the system definite where no sample constrains a control point.
  for (int i = 0; i < n; ++i) trip.emplace_back(i, i, 1e-12);
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  if (solver.info() != Eigen::Success) throw std::runtime_error("spline fit: factorization failed");
  const Eigen::VectorXd c = solver.solve(rhs);
  return SmoothingSpline(t0, h, std::vector<double>(c.data(), c.data() + n));
}

double SmoothingSpline::eval(double t, int order) const {
  const int spans = static_cast<int>(c_.size()) - 3;
  const double u = (t - t0_) / h_;
  const int i = std::clamp(static_cast<int>(std::floor(u)), 0, spans - 1);
  double b[4];
  basis(u - i, order, b);
  double v = 0;
  for (int a = 0; a < 4; ++a) v += b[a] * c_[i + a];
  return v / std::pow(h_, order);
}

}  // namespace lvio::sim
