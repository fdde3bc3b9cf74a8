// RouteIndex::nearest visits cells outwards from the query and skips what cannot matter. Its answer is defined by
// the plain scan of every cell of the query's square, row by row, that it replaced; this scan is written out here
// and the two must agree to the bit, ties included, on a route that passes the same streets many times.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "town.hpp"

namespace lvio::sim {
namespace {

// The full scan over the cells of the square q ± max_dist (the same grid as RouteIndex's constructor builds).
RouteIndex::Nearest scan_all(const std::vector<RoutePoint>& pts, double cell, const Eigen::Vector2d& q, double max_dist,
                             double prefer_first) {
  Eigen::Vector2d lo = pts[0].position.head<2>(), hi = lo;
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p.position.head<2>());
    hi = hi.cwiseMax(p.position.head<2>());
  }
  const double x0 = lo.x() - cell, y0 = lo.y() - cell;
  const int nx = static_cast<int>((hi.x() - x0) / cell) + 2, ny = static_cast<int>((hi.y() - y0) / cell) + 2;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nx) * ny);
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Eigen::Vector2d a = pts[i].position.head<2>(), b = pts[i + 1].position.head<2>();
    for (int y = static_cast<int>((std::min(a.y(), b.y()) - y0) / cell); y <= static_cast<int>((std::max(a.y(), b.y()) - y0) / cell); ++y)
      for (int x = static_cast<int>((std::min(a.x(), b.x()) - x0) / cell); x <= static_cast<int>((std::max(a.x(), b.x()) - x0) / cell); ++x)
        cells[static_cast<std::size_t>(y) * nx + x].push_back(static_cast<int>(i));
  }
  RouteIndex::Nearest best;
  const int cx0 = std::max(0, static_cast<int>(std::floor((q.x() - max_dist - x0) / cell)));
  const int cx1 = std::min(nx - 1, static_cast<int>(std::floor((q.x() + max_dist - x0) / cell)));
  const int cy0 = std::max(0, static_cast<int>(std::floor((q.y() - max_dist - y0) / cell)));
  const int cy1 = std::min(ny - 1, static_cast<int>(std::floor((q.y() + max_dist - y0) / cell)));
  struct Cand {
    int seg;
    double dist, u;
  };
  Cand top{-1, max_dist, 0}, first{-1, std::numeric_limits<double>::max(), 0};
  std::vector<Cand> close;
  for (int y = cy0; y <= cy1; ++y)
    for (int x = cx0; x <= cx1; ++x)
      for (int s : cells[static_cast<std::size_t>(y) * nx + x]) {
        const Eigen::Vector2d a = pts[s].position.head<2>(), b = pts[s + 1].position.head<2>();
        const Eigen::Vector2d ab = b - a;
        const double l2 = ab.squaredNorm();
        const double u = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
        const double d = (a + u * ab - q).norm();
        if (d <= top.dist) top = {s, d, u};
        if (prefer_first > 0 && d <= max_dist) close.push_back({s, d, u});
      }
  if (top.seg < 0) return best;
  Cand pick = top;
  if (prefer_first > 0) {
    for (const Cand& c : close)
      if (c.dist <= top.dist + prefer_first && (first.seg < 0 || c.seg < first.seg)) first = c;
    if (first.seg >= 0) {
      pick = first;
      for (const Cand& c : close)
        if (std::abs(c.seg - first.seg) <= 30 && c.dist < pick.dist) pick = c;
    }
  }
  const RoutePoint& a = pts[pick.seg];
  const RoutePoint& b = pts[pick.seg + 1];
  const Eigen::Vector2d ab = (b.position - a.position).head<2>();
  const Eigen::Vector2d dir = ab.norm() > 1e-9 ? Eigen::Vector2d(ab.normalized())
                                               : Eigen::Vector2d(std::cos(a.heading), std::sin(a.heading));
  const Eigen::Vector2d rel = q - a.position.head<2>();
  best.valid = true;
  best.distance = pick.dist;
  best.lateral = dir.x() * rel.y() - dir.y() * rel.x();
  best.along = a.along + pick.u * (b.along - a.along);
  best.t = a.t + pick.u * (b.t - a.t);
  best.ground_z = a.ground_z + pick.u * (b.ground_z - a.ground_z);
  best.heading = std::atan2(dir.y(), dir.x());
  return best;
}

// Eight laps of a rounded 120 m × 80 m block, 1 m apart, each lap a few decimetres off the last; a few points repeat
// (a stop) so that some segments have no length.
std::vector<RoutePoint> laps() {
  std::vector<RoutePoint> pts;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  double along = 0;
  for (int lap = 0; lap < 8; ++lap) {
    const double off = 0.4 * std::sin(lap * 1.3);
    for (int k = 0; k < 400; ++k) {
      const double a = 2 * M_PI * k / 400.0;
      RoutePoint p;
      const double r = 1.0 / std::pow(std::pow(std::abs(std::cos(a)) / 60.0, 4) + std::pow(std::abs(std::sin(a)) / 40.0, 4), 0.25);
      p.position = Eigen::Vector3d((r + off) * std::cos(a) + jitter(rng), (r + off) * std::sin(a) + jitter(rng), 0.0);
      p.heading = a + M_PI / 2;
      if (!pts.empty()) along += (p.position - pts.back().position).norm();
      p.along = along;
      p.t = pts.size() * 0.1;
      p.ground_z = 0.01 * p.position.x();
      pts.push_back(p);
      if (k % 97 == 0) pts.push_back(p);  // a stop: a segment of no length
    }
  }
  return pts;
}

void expect_same(const RouteIndex::Nearest& got, const RouteIndex::Nearest& want, const Eigen::Vector2d& q) {
  ASSERT_EQ(got.valid, want.valid) << q.transpose();
  if (!want.valid) return;
  EXPECT_EQ(got.distance, want.distance) << q.transpose();
  EXPECT_EQ(got.lateral, want.lateral) << q.transpose();
  EXPECT_EQ(got.along, want.along) << q.transpose();
  EXPECT_EQ(got.t, want.t) << q.transpose();
  EXPECT_EQ(got.ground_z, want.ground_z) << q.transpose();
  EXPECT_EQ(got.heading, want.heading) << q.transpose();
}

TEST(RouteIndex, NearestIsThePlainScanOfItsSquareOnARouteOfManyPasses) {
  const std::vector<RoutePoint> pts = laps();
  const RouteIndex index(pts, 8.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(-110, 110), y(-90, 90);
  int valid = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector2d q(x(rng), y(rng));
    for (double max_dist : {3.0, 20.0, 93.0})
      for (double prefer : {0.0, 1.0}) {
        const RouteIndex::Nearest want = scan_all(pts, 8.0, q, max_dist, prefer);
        expect_same(index.nearest(q, max_dist, prefer), want, q);
        valid += want.valid;
      }
  }
  EXPECT_GT(valid, 6000);  // most queries find the route
}

TEST(RouteIndex, NearestBreaksTiesAsThePlainScanDoes) {
  // Queries on and beside the route's own points, where two segments meet at one distance.
  const std::vector<RoutePoint> pts = laps();
  const RouteIndex index(pts, 8.0);
  for (std::size_t i = 0; i < pts.size(); i += 7) {
    const Eigen::Vector2d p = pts[i].position.head<2>();
    for (const Eigen::Vector2d& q : {p, Eigen::Vector2d(p + Eigen::Vector2d(0.0, 2.5)), Eigen::Vector2d(p - Eigen::Vector2d(4.0, 0.0))})
      for (double prefer : {0.0, 1.0}) expect_same(index.nearest(q, 20.0, prefer), scan_all(pts, 8.0, q, 20.0, prefer), q);
  }
}

}  // namespace
}  // namespace lvio::sim
