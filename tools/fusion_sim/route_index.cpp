// RouteIndex: the vehicle's path as a polyline with a spatial hash, for "where is the street" queries.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "town.hpp"

namespace lvio::sim {

RouteIndex::RouteIndex(std::vector<RoutePoint> points, double cell) : pts_(std::move(points)), cell_(cell) {
  if (pts_.size() < 2) return;
  Eigen::Vector2d lo = pts_[0].position.head<2>(), hi = lo;
  for (const auto& p : pts_) {
    lo = lo.cwiseMin(p.position.head<2>());
    hi = hi.cwiseMax(p.position.head<2>());
  }
  x0_ = lo.x() - cell_;
  y0_ = lo.y() - cell_;
  nx_ = static_cast<int>((hi.x() - x0_) / cell_) + 2;
  ny_ = static_cast<int>((hi.y() - y0_) / cell_) + 2;
  // Each segment is listed in every cell its bounding box touches, on the grid of cell_ and on the one kFine times
  // finer over the same area (the search's).
  auto list = [&](std::vector<std::vector<int>>& grid, double cell, int row) {
    for (std::size_t i = 0; i + 1 < pts_.size(); ++i) {
      const Eigen::Vector2d a = pts_[i].position.head<2>(), b = pts_[i + 1].position.head<2>();
      const int cx0 = static_cast<int>((std::min(a.x(), b.x()) - x0_) / cell), cx1 = static_cast<int>((std::max(a.x(), b.x()) - x0_) / cell);
      const int cy0 = static_cast<int>((std::min(a.y(), b.y()) - y0_) / cell), cy1 = static_cast<int>((std::max(a.y(), b.y()) - y0_) / cell);
      for (int y = cy0; y <= cy1; ++y)
        for (int x = cx0; x <= cx1; ++x) grid[static_cast<std::size_t>(y) * row + x].push_back(static_cast<int>(i));
    }
  };
  cells_.assign(static_cast<std::size_t>(nx_) * ny_, {});
  list(cells_, cell_, nx_);
  fine_.assign(static_cast<std::size_t>(nx_) * ny_ * kFine * kFine, {});
  list(fine_, cell_ / kFine, nx_ * kFine);
}

RouteIndex::Nearest RouteIndex::nearest(const Eigen::Vector2d& q, double max_dist, double prefer_first) const {
  Nearest best;
  if (cells_.empty()) return best;
  const int cx0 = std::max(0, static_cast<int>(std::floor((q.x() - max_dist - x0_) / cell_)));
  const int cx1 = std::min(nx_ - 1, static_cast<int>(std::floor((q.x() + max_dist - x0_) / cell_)));
  const int cy0 = std::max(0, static_cast<int>(std::floor((q.y() - max_dist - y0_) / cell_)));
  const int cy1 = std::min(ny_ - 1, static_cast<int>(std::floor((q.y() + max_dist - y0_) / cell_)));
  if (cx0 > cx1 || cy0 > cy1) return best;
  // The answer is defined by a scan of the square's cells row by row, each cell's segments in order: the nearest
  // segment wins, the last one scanned among equals. The search instead visits a finer grid outwards from q and
  // skips cells farther than what can still matter; where distances tie, the scan's order is recovered from the
  // segment's box: the scan meets a segment first in the first cell of its box inside the square, and last in the
  // last. A route that passes a street many times lists many segments per cell, so the square's scan was most of
  // the town's build.
  auto scan_keys = [&](int s) {
    const Eigen::Vector2d a = pts_[s].position.head<2>(), b = pts_[s + 1].position.head<2>();
    const int sx0 = static_cast<int>((std::min(a.x(), b.x()) - x0_) / cell_), sx1 = static_cast<int>((std::max(a.x(), b.x()) - x0_) / cell_);
    const int sy0 = static_cast<int>((std::min(a.y(), b.y()) - y0_) / cell_), sy1 = static_cast<int>((std::max(a.y(), b.y()) - y0_) / cell_);
    // (cell, segment) in scan order: a cell lists its segments by index.
    return std::make_pair(std::make_pair(static_cast<long>(std::max(sy0, cy0)) * nx_ + std::max(sx0, cx0), s),
                          std::make_pair(static_cast<long>(std::min(sy1, cy1)) * nx_ + std::min(sx1, cx1), s));
  };
  struct Cand {
    int seg;
    double dist, u;
  };
  Cand top{-1, max_dist, 0}, first{-1, std::numeric_limits<double>::max(), 0};
  std::vector<Cand> close;
  const double slack = prefer_first > 0 ? prefer_first : 0.0;
  const double fine = cell_ / kFine;
  const int fnx = nx_ * kFine;
  auto visit = [&](int x, int y) {
    const double dx = std::max({0.0, x0_ + x * fine - q.x(), q.x() - (x0_ + (x + 1) * fine)});
    const double dy = std::max({0.0, y0_ + y * fine - q.y(), q.y() - (y0_ + (y + 1) * fine)});
    if (std::hypot(dx, dy) > top.dist + slack) return;  // no segment here is nearer, or close enough to matter
    for (int s : fine_[static_cast<std::size_t>(y) * fnx + x]) {
      const Eigen::Vector2d a = pts_[s].position.head<2>(), b = pts_[s + 1].position.head<2>();
      const Eigen::Vector2d ab = b - a;
      const double l2 = ab.squaredNorm();
      const double u = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
      const double d = (a + u * ab - q).norm();
      if (d > max_dist) continue;
      if (top.seg < 0 || d < top.dist || (d == top.dist && s != top.seg && scan_keys(s).second > scan_keys(top.seg).second))
        top = {s, d, u};
      if (prefer_first > 0) close.push_back({s, d, u});
    }
  };
  // The fine cells of the square, and q's.
  const int fx0 = cx0 * kFine, fx1 = cx1 * kFine + kFine - 1, fy0 = cy0 * kFine, fy1 = cy1 * kFine + kFine - 1;
  const int qx = static_cast<int>(std::floor((q.x() - x0_) / fine)), qy = static_cast<int>(std::floor((q.y() - y0_) / fine));
  const int rings = std::max({qx - fx0, fx1 - qx, qy - fy0, fy1 - qy});
  for (int r = 0; r <= rings; ++r) {
    if (r > 0 && (r - 1) * fine > top.dist + slack) break;  // every cell of this ring is farther
    for (int y = std::max(fy0, qy - r); y <= std::min(fy1, qy + r); ++y) {
      if (y == qy - r || y == qy + r) {
        for (int x = std::max(fx0, qx - r); x <= std::min(fx1, qx + r); ++x) visit(x, y);
      } else {
        if (qx - r >= fx0 && qx - r <= fx1) visit(qx - r, y);
        if (qx + r >= fx0 && qx + r <= fx1) visit(qx + r, y);
      }
    }
  }
  if (top.seg < 0) return best;
  Cand pick = top;
  if (prefer_first > 0) {
    // The earliest pass within prefer_first of the nearest distance, then its own nearest segment (the first
    // scanned among equals).
    for (const Cand& c : close)
      if (c.dist <= top.dist + prefer_first && (first.seg < 0 || c.seg < first.seg)) first = c;
    if (first.seg >= 0) {
      pick = first;
      for (const Cand& c : close)
        if (std::abs(c.seg - first.seg) <= 30 && c.seg != first.seg &&
            (c.dist < pick.dist || (c.dist == pick.dist && pick.seg != first.seg && c.seg != pick.seg &&
                                    scan_keys(c.seg).first < scan_keys(pick.seg).first)))
          pick = c;
    }
  }
  const RoutePoint& a = pts_[pick.seg];
  const RoutePoint& b = pts_[pick.seg + 1];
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

double RouteIndex::ground_height(const Eigen::Vector2d& q) const {
  // Gaussian weights (sigma 5 m) over route points within a growing radius.
  for (double r = 24.0; r < 1e5; r *= 2) {
    const int cx0 = std::max(0, static_cast<int>(std::floor((q.x() - r - x0_) / cell_)));
    const int cx1 = std::min(nx_ - 1, static_cast<int>(std::floor((q.x() + r - x0_) / cell_)));
    const int cy0 = std::max(0, static_cast<int>(std::floor((q.y() - r - y0_) / cell_)));
    const int cy1 = std::min(ny_ - 1, static_cast<int>(std::floor((q.y() + r - y0_) / cell_)));
    double dmin2 = std::numeric_limits<double>::max();
    std::vector<std::pair<double, double>> near;  // (d^2, z)
    for (int y = cy0; y <= cy1; ++y)
      for (int x = cx0; x <= cx1; ++x)
        for (int s : cells_[static_cast<std::size_t>(y) * nx_ + x]) {
          // A segment is listed in every cell its box touches: count it once, in the cell of its start point.
          const Eigen::Vector2d a = pts_[s].position.head<2>();
          if (static_cast<int>((a.x() - x0_) / cell_) != x || static_cast<int>((a.y() - y0_) / cell_) != y) continue;
          const double d2 = (a - q).squaredNorm();
          if (d2 > r * r) continue;
          near.emplace_back(d2, pts_[s].ground_z);
          dmin2 = std::min(dmin2, d2);
        }
    if (near.empty()) continue;
    const double s2 = 2.0 * 5.0 * 5.0;
    double sw = 0, sz = 0;
    for (const auto& [d2, z] : near) {
      const double wgt = std::exp(-(d2 - dmin2) / s2);
      sw += wgt;
      sz += wgt * z;
    }
    return sz / sw;
  }
  return pts_.empty() ? 0.0 : pts_.front().ground_z;
}

RoutePoint RouteIndex::at_along(double s) const {
  if (pts_.empty()) return {};
  if (s <= pts_.front().along) return pts_.front();
  if (s >= pts_.back().along) return pts_.back();
  const auto it = std::lower_bound(pts_.begin(), pts_.end(), s,
                                   [](const RoutePoint& p, double v) { return p.along < v; });
  const RoutePoint& b = *it;
  const RoutePoint& a = *(it - 1);
  const double u = (b.along > a.along) ? (s - a.along) / (b.along - a.along) : 0.0;
  RoutePoint r;
  r.position = a.position + u * (b.position - a.position);
  r.heading = std::atan2(b.position.y() - a.position.y(), b.position.x() - a.position.x());
  r.along = s;
  r.t = a.t + u * (b.t - a.t);
  r.ground_z = a.ground_z + u * (b.ground_z - a.ground_z);
  return r;
}

}  // namespace lvio::sim
