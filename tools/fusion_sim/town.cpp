#include "town.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rng.hpp"

namespace lvio::sim {

bool in_spans(const std::vector<Span>& spans, double t) {
  for (const Span& s : spans)
    if (t >= s.first && t < s.second) return true;
  return false;
}

float face_shade(const Eigen::Vector3d& n, const Eigen::Vector3d& sun) {
  // Sky light (more from above) plus the sun on faces turned to it.
  const double sky = 0.50 + 0.12 * n.z();
  return static_cast<float>(sky + 0.42 * std::max(0.0, n.dot(sun)));
}

// ---------------------------------------------------------------------------------------------- RouteIndex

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
  cells_.assign(static_cast<std::size_t>(nx_) * ny_, {});
  for (std::size_t i = 0; i + 1 < pts_.size(); ++i) {
    const Eigen::Vector2d a = pts_[i].position.head<2>(), b = pts_[i + 1].position.head<2>();
    const int cx0 = static_cast<int>((std::min(a.x(), b.x()) - x0_) / cell_), cx1 = static_cast<int>((std::max(a.x(), b.x()) - x0_) / cell_);
    const int cy0 = static_cast<int>((std::min(a.y(), b.y()) - y0_) / cell_), cy1 = static_cast<int>((std::max(a.y(), b.y()) - y0_) / cell_);
    for (int y = cy0; y <= cy1; ++y)
      for (int x = cx0; x <= cx1; ++x) cells_[static_cast<std::size_t>(y) * nx_ + x].push_back(static_cast<int>(i));
  }
  // The same segments on a grid kFine times finer, over the same area, for the search.
  const double fine = cell_ / kFine;
  fine_.assign(static_cast<std::size_t>(nx_) * ny_ * kFine * kFine, {});
  for (std::size_t i = 0; i + 1 < pts_.size(); ++i) {
    const Eigen::Vector2d a = pts_[i].position.head<2>(), b = pts_[i + 1].position.head<2>();
    const int fx0 = static_cast<int>((std::min(a.x(), b.x()) - x0_) / fine), fx1 = static_cast<int>((std::max(a.x(), b.x()) - x0_) / fine);
    const int fy0 = static_cast<int>((std::min(a.y(), b.y()) - y0_) / fine), fy1 = static_cast<int>((std::max(a.y(), b.y()) - y0_) / fine);
    for (int y = fy0; y <= fy1; ++y)
      for (int x = fx0; x <= fx1; ++x) fine_[static_cast<std::size_t>(y) * nx_ * kFine + x].push_back(static_cast<int>(i));
  }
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

std::vector<RoutePoint> sample_route(const Trajectory& traj, const Rig& rig, double t_from, double t_to) {
  t_from = std::max(t_from, traj.t_begin());
  t_to = std::min(t_to, traj.t_end());
  std::vector<RoutePoint> pts;
  const double gz = rig.ground_z_in_body();
  auto make = [&](double t) {
    const BodyState s = traj.at(t);
    RoutePoint p;
    p.position = s.pose.translation();
    p.heading = s.velocity.head<2>().norm() > 0.5 ? std::atan2(s.velocity.y(), s.velocity.x()) : s.yaw;
    p.t = t;
    p.ground_z = (s.pose * Eigen::Vector3d(0, 0, gz)).z();
    return p;
  };
  pts.push_back(make(t_from));
  for (double t = t_from + 0.02; t <= t_to; t += 0.02) {
    RoutePoint p = make(t);
    if ((p.position - pts.back().position).head<2>().norm() >= 1.0) pts.push_back(p);
  }
  // The street goes on 60 m beyond both ends, straight, so that nothing ends in view.
  auto extend = [&](const RoutePoint& end, double dir_sign) {
    std::vector<RoutePoint> ext;
    for (int k = 1; k <= 60; ++k) {
      RoutePoint p = end;
      p.position += dir_sign * k * Eigen::Vector3d(std::cos(end.heading), std::sin(end.heading), 0);
      ext.push_back(p);
    }
    return ext;
  };
  std::vector<RoutePoint> before = extend(pts.front(), -1.0), after = extend(pts.back(), 1.0);
  std::reverse(before.begin(), before.end());
  std::vector<RoutePoint> all = before;
  all.insert(all.end(), pts.begin(), pts.end());
  all.insert(all.end(), after.begin(), after.end());
  double along = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (i > 0) along += (all[i].position - all[i - 1].position).head<2>().norm();
    all[i].along = along;
  }
  return all;
}

// ---------------------------------------------------------------------------------------------- the town

namespace {

// Free space at 1 m resolution: buildings, hedges and walls mark their footprints.
class Occupancy {
 public:
  Occupancy(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) : x0_(lo.x()), y0_(lo.y()) {
    nx_ = static_cast<int>(hi.x() - lo.x()) + 2;
    ny_ = static_cast<int>(hi.y() - lo.y()) + 2;
    cells_.assign(static_cast<std::size_t>(nx_) * ny_, 0);
  }
  // Oriented rectangle (centre, heading, length, width), grown by margin.
  bool free_rect(const Eigen::Vector2d& c, double h, double l, double w, double margin) const {
    bool ok = true;
    visit(c, h, l + 2 * margin, w + 2 * margin, [&](std::size_t k) { ok = ok && cells_[k] == 0; });
    return ok;
  }
  void mark_rect(const Eigen::Vector2d& c, double h, double l, double w) {
    visit(c, h, l, w, [&](std::size_t k) { cells_[k] = 1; });
  }
  bool free_disc(const Eigen::Vector2d& c, double r) const { return free_rect(c, 0.0, 2 * r, 2 * r, 0.0); }

 private:
  template <class F>
  void visit(const Eigen::Vector2d& c, double h, double l, double w, F f) const {
    const Eigen::Vector2d ex(std::cos(h), std::sin(h)), ey(-ex.y(), ex.x());
    const double r = 0.5 * std::hypot(l, w);
    for (int y = static_cast<int>(c.y() - r - y0_); y <= static_cast<int>(c.y() + r - y0_) + 1; ++y)
      for (int x = static_cast<int>(c.x() - r - x0_); x <= static_cast<int>(c.x() + r - x0_) + 1; ++x) {
        if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
        const Eigen::Vector2d p(x0_ + x + 0.5, y0_ + y + 0.5);
        const Eigen::Vector2d d = p - c;
        if (std::abs(d.dot(ex)) <= l / 2 + 0.5 && std::abs(d.dot(ey)) <= w / 2 + 0.5)
          f(static_cast<std::size_t>(y) * nx_ + x);
      }
  }
  double x0_, y0_;
  int nx_, ny_;
  std::vector<std::uint8_t> cells_;
};

struct TownBuilder {
  World& w;
  const TownOptions& opt;
  const StreetProfile& sp;
  Occupancy occ;

  double seq_time(double t) const { return t - opt.sequence_start; }
  bool poor(double t) const { return in_spans(opt.texture_poor, seq_time(t)); }
  bool corridor(double t) const { return in_spans(opt.lidar_degenerate, seq_time(t)); }

  // No point of the rectangle may be on the street (road or sidewalk) of any pass of the route.
  bool clear_of_street(const Eigen::Vector2d& c, double h, double l, double wd, double margin) const {
    const Eigen::Vector2d ex(std::cos(h), std::sin(h)), ey(-ex.y(), ex.x());
    const int nl = std::max(2, static_cast<int>(std::ceil(l))), nw = std::max(2, static_cast<int>(std::ceil(wd)));
    for (int i = 0; i <= nl; ++i)
      for (int j = 0; j <= nw; ++j) {
        if (i != 0 && i != nl && j != 0 && j != nw) continue;  // the outline is enough
        const Eigen::Vector2d p = c + ex * (l * (static_cast<double>(i) / nl - 0.5)) + ey * (wd * (static_cast<double>(j) / nw - 0.5));
        const RouteIndex::Nearest n = w.route.nearest(p, 20.0);
        if (!n.valid) continue;
        if (n.lateral >= 0 && n.lateral < sp.road_left + sp.sidewalk + margin) return false;
        if (n.lateral < 0 && n.lateral > sp.road_right - sp.sidewalk - margin) return false;
      }
    return true;
  }

  void shade(Solid& s) const {
    for (Face& f : s.faces) f.material.shade = face_shade(f.normal, w.sun);
  }

  void add(Solid s) {
    shade(s);
    w.scene.solids.push_back(std::move(s));
  }

  Material mat(const Texture* albedo, const Texture* detail, float a, float b, bool flat) const {
    Material m;
    m.albedo = flat ? &w.lib.flat : albedo;
    m.detail = flat ? &w.lib.flat_detail : detail;
    m.refl_a = a;
    m.refl_b = b;
    return m;
  }

  void buildings(int side, Rng& rng) {
    const double len = w.route.length();
    double a = 0;
    while (a < len) {
      const bool big_gap = rng.chance(0.12);
      const double gap = big_gap ? rng.uniform(12, 25) : rng.uniform(0.3, 3.0);
      const double L = rng.uniform(9, 24), D = rng.uniform(8, 14), H = rng.uniform(7, 15.5);
      const double setback = rng.uniform(0.3, 3.5);
      const int style = rng.uniform_int(0, static_cast<int>(w.lib.facades.size()) - 1);
      const double u_off = rng.uniform(0, 16);
      const double ac = a + gap + L / 2;
      const RoutePoint rp = w.route.at_along(ac);
      if (big_gap) hedge(side, a + 1.0, a + gap - 1.0, rng);
      if (corridor(rp.t) || corridor(w.route.at_along(ac - L / 2).t) || corridor(w.route.at_along(ac + L / 2).t)) {
        a = ac + L / 2;
        continue;
      }
      const double front = side > 0 ? sp.road_left + sp.sidewalk + setback : sp.road_right - sp.sidewalk - setback;
      const Eigen::Vector2d nl(-std::sin(rp.heading), std::cos(rp.heading));
      const Eigen::Vector2d c = rp.position.head<2>() + nl * (front + side * D / 2);
      // Occupancy first: on a route that passes again, most candidates stand where an earlier pass built.
      if (!occ.free_rect(c, rp.heading, L, D, 0.5) || !clear_of_street(c, rp.heading, L, D, 0.0)) {
        a += 2.0;
        continue;
      }
      double zmin = std::numeric_limits<double>::max();
      const Eigen::Vector2d ex(std::cos(rp.heading), std::sin(rp.heading));
      for (int i = -1; i <= 1; i += 2)
        for (int j = -1; j <= 1; j += 2)
          zmin = std::min(zmin, w.route.ground_height(c + ex * (i * L / 2) + nl * (j * D / 2)));
      const double z_front = w.route.ground_height(c - nl * (side * D / 2));
      const double base = zmin - 0.8;  // walls go below the ground so that no gap shows on slopes
      const bool flat = poor(rp.t);
      BoxFaces bf;
      bf.side = mat(&w.lib.facades[style], &w.lib.facade_grime, 0.12f, 0.5f, flat);
      bf.top = mat(&w.lib.roof, nullptr, 0.08f, 0.4f, flat);
      bf.side_texels_per_m = TextureLibrary::kFacadeTexelsPerMetre;
      bf.side_v_top = (z_front + TextureLibrary::kFacadeSize) - base;
      bf.side_u_offset = u_off;
      bf.detail_texels_per_m = flat ? 0 : 4.0;
      add(make_box(Eigen::Vector3d(c.x(), c.y(), base), rp.heading, L, D, (z_front + H) - base, bf));
      occ.mark_rect(c, rp.heading, L, D);
      ++w.stats.buildings;
      a = ac + L / 2;
    }
  }

  void hedge(int side, double a0, double a1, Rng& rng) {
    if (a1 - a0 < 3) return;
    const RoutePoint rp = w.route.at_along(0.5 * (a0 + a1));
    if (corridor(rp.t)) return;
    const double lat = side > 0 ? sp.road_left + sp.sidewalk + 0.6 : sp.road_right - sp.sidewalk - 0.6;
    const Eigen::Vector2d nl(-std::sin(rp.heading), std::cos(rp.heading));
    const Eigen::Vector2d c = rp.position.head<2>() + nl * lat;
    const double L = a1 - a0, D = 0.8;
    if (!clear_of_street(c, rp.heading, L, D, 0.0) || !occ.free_rect(c, rp.heading, L, D, 0.2)) return;
    const double z = w.route.ground_height(c) - 0.3;
    BoxFaces bf;
    bf.side = mat(&w.lib.hedge, nullptr, 0.3f, 0.4f, poor(rp.t));
    bf.top = bf.side;
    bf.side_texels_per_m = 48;
    bf.top_texels_per_m = 48;
    bf.side_u_offset = rng.uniform(0, 10);
    add(make_box(Eigen::Vector3d(c.x(), c.y(), z), rp.heading, L, D, 0.3 + rng.uniform(1.0, 1.6), bf));
    occ.mark_rect(c, rp.heading, L, D);
    ++w.stats.hedges;
  }

  void trees(int side, Rng& rng) {
    const double len = w.route.length();
    for (double a = rng.uniform(0, 10); a < len; a += rng.uniform(9, 22)) {
      const RoutePoint rp = w.route.at_along(a);
      if (corridor(rp.t)) continue;
      const bool in_grass = rng.chance(0.35);
      const double lat = side > 0 ? sp.road_left + (in_grass ? sp.sidewalk + rng.uniform(2, 8) : sp.sidewalk - 0.8)
                                  : sp.road_right - (in_grass ? sp.sidewalk + rng.uniform(2, 8) : sp.sidewalk - 0.8);
      const Eigen::Vector2d nl(-std::sin(rp.heading), std::cos(rp.heading));
      const Eigen::Vector2d c = rp.position.head<2>() + nl * lat;
      const RouteIndex::Nearest n = w.route.nearest(c, 20.0);
      if (n.valid && std::abs(n.lateral) < std::abs(lat) - 0.5) continue;  // too close to another pass
      const double rxy = rng.uniform(1.6, 3.0), rz = rxy * rng.uniform(0.85, 1.25);
      if (!occ.free_disc(c, 0.5) || !occ.free_disc(c, rxy * 0.8)) continue;
      const double trunk_h = rng.uniform(2.4, 3.4), r_trunk = rng.uniform(0.12, 0.22);
      const double z = w.route.ground_height(c);
      const bool flat = poor(rp.t);
      const Material bark = mat(&w.lib.bark, nullptr, 0.25f, 0.4f, flat);
      const Material leaves = mat(&w.lib.leaves, nullptr, 0.35f, 0.35f, flat);
      const double cz = z + trunk_h + rz * 0.7;
      add(make_prism(Eigen::Vector3d(c.x(), c.y(), z - 0.3), r_trunk, 7, cz - z + 0.3, bark, 64));
      add(make_ellipsoid_crown(Eigen::Vector3d(c.x(), c.y(), cz), rxy, rz, leaves, 48, rng.uniform(0, M_PI)));
      const double ang = rng.uniform(0, 2 * M_PI);
      const Eigen::Vector2d off = 0.55 * rxy * Eigen::Vector2d(std::cos(ang), std::sin(ang));
      add(make_ellipsoid_crown(Eigen::Vector3d(c.x() + off.x(), c.y() + off.y(), cz + 0.35 * rz), 0.6 * rxy, 0.6 * rz,
                               leaves, 48, rng.uniform(0, M_PI)));
      occ.mark_rect(c, 0.0, 1.0, 1.0);
      ++w.stats.trees;
    }
  }

  void street_furniture(Rng& rng, const Texture* sign_tex) {
    const double len = w.route.length();
    // Street lamps on the right, every 28-40 m; signs every 60-120 m.
    for (double a = rng.uniform(0, 20); a < len; a += rng.uniform(28, 40)) {
      const RoutePoint rp = w.route.at_along(a);
      if (corridor(rp.t)) continue;
      const Eigen::Vector2d nl(-std::sin(rp.heading), std::cos(rp.heading));
      const Eigen::Vector2d c = rp.position.head<2>() + nl * (sp.road_right - 0.45);
      const RouteIndex::Nearest n = w.route.nearest(c, 20.0);
      if (n.valid && std::abs(n.lateral) < std::abs(sp.road_right) + 0.2) continue;
      if (!occ.free_disc(c, 0.4)) continue;
      const double z = w.route.ground_height(c);
      const double h = rng.uniform(6.0, 7.5);
      const bool flat = poor(rp.t);
      const Material metal = mat(&w.lib.metal, nullptr, 0.35f, 0.45f, flat);
      add(make_prism(Eigen::Vector3d(c.x(), c.y(), z - 0.3), 0.09, 8, h + 0.3, metal, 64));
      BoxFaces bf;
      bf.side = metal;
      bf.top = metal;
      const Eigen::Vector2d arm = c + nl * 0.75;
      add(make_box(Eigen::Vector3d(arm.x(), arm.y(), z + h - 0.25), rp.heading + M_PI / 2, 1.5, 0.08, 0.08, bf));
      const Eigen::Vector2d head = c + nl * 1.45;
      add(make_box(Eigen::Vector3d(head.x(), head.y(), z + h - 0.4), rp.heading + M_PI / 2, 0.6, 0.3, 0.15, bf));
      ++w.stats.lamps;
    }
    for (double a = rng.uniform(10, 60); a < len; a += rng.uniform(60, 120)) {
      const RoutePoint rp = w.route.at_along(a);
      if (corridor(rp.t)) continue;
      const Eigen::Vector2d nl(-std::sin(rp.heading), std::cos(rp.heading));
      const Eigen::Vector2d c = rp.position.head<2>() + nl * (sp.road_right - 0.35);
      const RouteIndex::Nearest n = w.route.nearest(c, 20.0);
      if (n.valid && std::abs(n.lateral) < std::abs(sp.road_right) + 0.2) continue;
      if (!occ.free_disc(c, 0.5)) continue;
      const double z = w.route.ground_height(c);
      const bool flat = poor(rp.t);
      const Material metal = mat(&w.lib.metal, nullptr, 0.35f, 0.45f, flat);
      add(make_prism(Eigen::Vector3d(c.x(), c.y(), z - 0.3), 0.035, 6, 2.3 + 0.3, metal, 64));
      BoxFaces bf;
      bf.side = mat(sign_tex, nullptr, 0.85f, 0.1f, flat);  // retro-reflective plate
      bf.top = bf.side;
      bf.side_texels_per_m = 64.0 / 0.65;  // the 64-texel sign spans the 0.65 m plate
      bf.side_v_top = 0.65;
      bf.side_u_offset = 0.0;
      add(make_box(Eigen::Vector3d(c.x(), c.y(), z + 2.3), rp.heading, 0.04, 0.65, 0.65, bf));
      ++w.stats.signs;
    }
  }

  void corridor_walls() {
    const double len = w.route.length();
    for (double a = 0; a < len; a += 4.0) {
      const RoutePoint p0 = w.route.at_along(a), p1 = w.route.at_along(std::min(len, a + 4.0));
      if (!corridor(p0.t) && !corridor(p1.t)) continue;
      const Eigen::Vector2d d = (p1.position - p0.position).head<2>();
      if (d.norm() < 0.5) continue;
      const double h = std::atan2(d.y(), d.x());
      const Eigen::Vector2d nl(-std::sin(h), std::cos(h));
      const Eigen::Vector2d mid = 0.5 * (p0.position + p1.position).head<2>();
      for (int side = -1; side <= 1; side += 2) {
        const double lat = side > 0 ? sp.road_left + sp.sidewalk + 0.25 : sp.road_right - sp.sidewalk - 0.25;
        const Eigen::Vector2d c = mid + nl * lat;
        if (!clear_of_street(c, h, d.norm() + 0.3, 0.5, -0.3)) continue;
        const double z = w.route.ground_height(c) - 0.8;
        BoxFaces bf;
        bf.side = mat(&w.lib.concrete, &w.lib.facade_grime, 0.2f, 0.3f, poor(p0.t));
        bf.top = bf.side;
        bf.side_texels_per_m = 32;
        bf.top_texels_per_m = 32;
        bf.side_u_offset = a;
        bf.detail_texels_per_m = 4.0;
        add(make_box(Eigen::Vector3d(c.x(), c.y(), z), h, d.norm() + 0.3, 0.5, 7.8, bf));
        occ.mark_rect(c, h, d.norm() + 0.3, 0.5);
        ++w.stats.corridor_walls;
      }
    }
  }
};

const Texture* make_sign_texture(World& w) {
  const int N = 64;
  std::vector<std::uint8_t> t(N * N);
  for (int y = 0; y < N; ++y)
    for (int x = 0; x < N; ++x) {
      const double r = std::hypot(x + 0.5 - N / 2.0, y + 0.5 - N / 2.0) / (N / 2.0);
      std::uint8_t v = 120;  // back of the plate
      if (r < 0.95) v = 235;
      if (r < 0.95 && r > 0.72) v = 55;
      if (r < 0.55 && std::abs(y + 0.5 - N / 2.0) < 6) v = 40;
      t[y * N + x] = v;
    }
  w.tile_textures.emplace_back(N, N, std::move(t), false);
  return &w.tile_textures.back();
}

}  // namespace

std::unique_ptr<World> build_town(const Trajectory& traj, const Rig& rig, double t_from, double t_to,
                                  const TownOptions& opt) {
  const auto stage = [&](const char* name) {
    if (opt.progress) opt.progress(name);
  };
  auto world = std::make_unique<World>();
  World& w = *world;
  stage("textures");
  w.lib = make_texture_library(opt.seed);
  stage("route");
  w.route = RouteIndex(sample_route(traj, rig, t_from, t_to));
  Eigen::Vector2d lo = w.route.points().front().position.head<2>(), hi = lo;
  for (const RoutePoint& p : w.route.points()) {
    lo = lo.cwiseMin(p.position.head<2>());
    hi = hi.cwiseMax(p.position.head<2>());
  }
  TownBuilder b{w, opt, opt.street, Occupancy(lo.array() - 60.0, hi.array() + 60.0)};
  stage("buildings");
  b.corridor_walls();
  Rng left(stream_seed(opt.seed, Stream::Scene, 1)), right(stream_seed(opt.seed, Stream::Scene, 2));
  b.buildings(+1, left);
  b.buildings(-1, right);
  stage("trees");
  Rng tl(stream_seed(opt.seed, Stream::Scene, 3)), tr(stream_seed(opt.seed, Stream::Scene, 4));
  b.trees(+1, tl);
  b.trees(-1, tr);
  stage("street furniture");
  Rng fr(stream_seed(opt.seed, Stream::Scene, 5));
  b.street_furniture(fr, make_sign_texture(w));
  stage("ground");
  add_ground(w, opt);
  stage("scene index");
  w.scene.build_grid(4.0);
  return world;
}

}  // namespace lvio::sim
