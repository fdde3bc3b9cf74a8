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
