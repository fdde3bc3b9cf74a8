#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace lvio::sim {

void Face::finish() {
  if (vertices.size() < 3) throw std::logic_error("face with fewer than 3 vertices");
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < vertices.size(); ++i)  // Newell's method
    n += vertices[i].cross(vertices[(i + 1) % vertices.size()]);
  normal = n.normalized();
  offset = normal.dot(vertices[0]);
  edge_normals.clear();
  edge_offsets.clear();
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Eigen::Vector3d& a = vertices[i];
    const Eigen::Vector3d& b = vertices[(i + 1) % vertices.size()];
    const Eigen::Vector3d en = normal.cross(b - a).normalized();  // points into the polygon
    edge_normals.push_back(en);
    edge_offsets.push_back(en.dot(a));
  }
}

void Solid::finish() {
  lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  hi = -lo;
  for (Face& f : faces) {
    f.finish();
    for (const auto& v : f.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  }
}

void Scene::build_grid(double cell_size) {
  cell_ = cell_size;
  Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max()), hi = -lo;
  for (const Solid& s : solids) {
    lo = lo.cwiseMin(s.lo.head<2>());
    hi = hi.cwiseMax(s.hi.head<2>());
  }
  for (const Face& f : ground)
    for (const auto& v : f.vertices) {
      lo = lo.cwiseMin(v.head<2>());
      hi = hi.cwiseMax(v.head<2>());
    }
  if (solids.empty() && ground.empty()) lo = hi = Eigen::Vector2d::Zero();
  gx0_ = std::floor(lo.x() / cell_) * cell_ - cell_;
  gy0_ = std::floor(lo.y() / cell_) * cell_ - cell_;
  nx_ = static_cast<int>(std::ceil((hi.x() - gx0_) / cell_)) + 2;
  ny_ = static_cast<int>(std::ceil((hi.y() - gy0_) / cell_)) + 2;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nx_) * ny_);
  auto add = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, int item) {
    const int x0 = std::max(0, static_cast<int>(std::floor((a.x() - gx0_) / cell_)));
    const int y0 = std::max(0, static_cast<int>(std::floor((a.y() - gy0_) / cell_)));
    const int x1 = std::min(nx_ - 1, static_cast<int>(std::floor((b.x() - gx0_) / cell_)));
    const int y1 = std::min(ny_ - 1, static_cast<int>(std::floor((b.y() - gy0_) / cell_)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells[static_cast<std::size_t>(y) * nx_ + x].push_back(item);
  };
  // Solids go into the cells their footprint (the convex hull of their vertices in x, y) overlaps; ground
  // triangles into the cells of their bounding box shrunk by a hair (tiles are cell-aligned).
  for (std::size_t i = 0; i < solids.size(); ++i) {
    std::vector<Eigen::Vector2d> pts;
    for (const Face& f : solids[i].faces)
      for (const auto& v : f.vertices) pts.push_back(v.head<2>());
    std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
    });
    std::vector<Eigen::Vector2d> hull;  // Andrew's monotone chain
    auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
    };
    for (int pass = 0; pass < 2; ++pass) {
      const std::size_t base = hull.size();
      for (std::size_t k = 0; k < pts.size(); ++k) {
        const Eigen::Vector2d& p = pass == 0 ? pts[k] : pts[pts.size() - 1 - k];
        while (hull.size() >= base + 2 && cross(hull[hull.size() - 2], hull.back(), p) <= 0) hull.pop_back();
        hull.push_back(p);
      }
      hull.pop_back();
    }
    const Eigen::Vector2d lo2 = solids[i].lo.head<2>(), hi2 = solids[i].hi.head<2>();
    const int x0 = std::max(0, static_cast<int>(std::floor((lo2.x() - gx0_) / cell_)));
    const int y0 = std::max(0, static_cast<int>(std::floor((lo2.y() - gy0_) / cell_)));
    const int x1 = std::min(nx_ - 1, static_cast<int>(std::floor((hi2.x() - gx0_) / cell_)));
    const int y1 = std::min(ny_ - 1, static_cast<int>(std::floor((hi2.y() - gy0_) / cell_)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double ax = gx0_ + x * cell_ - 1e-6, bx = ax + cell_ + 2e-6;
        const double ay = gy0_ + y * cell_ - 1e-6, by = ay + cell_ + 2e-6;
        bool separated = false;
        for (std::size_t k = 0; k < hull.size() && !separated && hull.size() >= 3; ++k) {
          const Eigen::Vector2d e = hull[(k + 1) % hull.size()] - hull[k];
          const Eigen::Vector2d n(e.y(), -e.x());  // outward for a counter-clockwise hull
          const double h = n.dot(hull[k]);
          // The cell is outside this edge if all its corners are beyond it.
          const double m = std::min({n.dot(Eigen::Vector2d(ax, ay)), n.dot(Eigen::Vector2d(bx, ay)),
                                     n.dot(Eigen::Vector2d(ax, by)), n.dot(Eigen::Vector2d(bx, by))});
          separated = m > h;
        }
        if (!separated) cells[static_cast<std::size_t>(y) * nx_ + x].push_back(static_cast<int>(i));
      }
  }
  const double eps = 1e-6;
  for (std::size_t i = 0; i < ground.size(); ++i) {
    Eigen::Vector2d a = ground[i].vertices[0].head<2>(), b = a;
    for (const auto& v : ground[i].vertices) {
      a = a.cwiseMin(v.head<2>());
      b = b.cwiseMax(v.head<2>());
    }
    add(a.array() + eps, b.array() - eps, ~static_cast<int>(i));
  }
  solid_refs_.clear();
  planes_.clear();
  triangles_.clear();
  for (const Solid& s : solids) {
    solid_refs_.push_back({s.lo, s.hi, static_cast<int>(planes_.size()), static_cast<int>(s.faces.size())});
    for (const Face& f : s.faces) planes_.push_back({f.normal, f.offset});
  }
  for (const Face& f : ground) {
    if (f.edge_normals.size() != 3) throw std::logic_error("ground faces must be triangles");
    Triangle t{{f.normal, f.offset}, {}};
    for (int k = 0; k < 3; ++k) t.edges[k] = {f.edge_normals[k], f.edge_offsets[k]};
    triangles_.push_back(t);
  }
  start_.assign(cells.size() + 1, 0);
  items_.clear();
  cell_z_.assign(cells.size(), {std::numeric_limits<double>::max(), -std::numeric_limits<double>::max()});
  for (std::size_t c = 0; c < cells.size(); ++c) {
    start_[c] = static_cast<int>(items_.size());
    items_.insert(items_.end(), cells[c].begin(), cells[c].end());
    for (int item : cells[c]) {
      auto& z = cell_z_[c];
      if (item >= 0) {
        z.first = std::min(z.first, solids[item].lo.z());
        z.second = std::max(z.second, solids[item].hi.z());
      } else {
        for (const auto& v : ground[~item].vertices) {
          z.first = std::min(z.first, v.z());
          z.second = std::max(z.second, v.z());
        }
      }
    }
  }
  start_[cells.size()] = static_cast<int>(items_.size());
}

namespace {

}  // namespace

bool Scene::raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
                    RayHit& hit) const {
  if (nx_ == 0) return false;
  // Clip the ray's x, y to the grid.
  double t0 = t_min, t1 = t_max;
  const double gx1 = gx0_ + nx_ * cell_, gy1 = gy0_ + ny_ * cell_;
  for (int a = 0; a < 2; ++a) {
    const double lo = a == 0 ? gx0_ : gy0_, hi = a == 0 ? gx1 : gy1;
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo || o[a] >= hi) return false;
    } else {
      double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
  }
  if (t0 > t1) return false;
  const Eigen::Vector3d p0 = o + (t0 + 1e-9) * d;
  int cx = std::clamp(static_cast<int>(std::floor((p0.x() - gx0_) / cell_)), 0, nx_ - 1);
  int cy = std::clamp(static_cast<int>(std::floor((p0.y() - gy0_) / cell_)), 0, ny_ - 1);
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double dtx = std::abs(d.x()) > 1e-15 ? cell_ / std::abs(d.x()) : inf;
  const double dty = std::abs(d.y()) > 1e-15 ? cell_ / std::abs(d.y()) : inf;
  double tx = std::abs(d.x()) > 1e-15 ? (gx0_ + (cx + (sx > 0 ? 1 : 0)) * cell_ - o.x()) / d.x() : inf;
  double ty = std::abs(d.y()) > 1e-15 ? (gy0_ + (cy + (sy > 0 ? 1 : 0)) * cell_ - o.y()) / d.y() : inf;
  double best = t_max;
  const Face* best_face = nullptr;
  const Eigen::Vector3d inv_d(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  double t_enter = t0;
  while (true) {
    const int c = cy * nx_ + cx;
    // Skip the cell's items when the ray passes above or below all of them in this cell: a hit lies in the
    // cell of its point, which lists the item too (margin: rounding at cell borders, far below a millimetre).
    const double t_out = std::min({tx, ty, t1});
    const double za = o.z() + t_enter * d.z(), zb = o.z() + t_out * d.z();
    const bool skip = std::min(za, zb) > cell_z_[c].second + 1e-3 || std::max(za, zb) < cell_z_[c].first - 1e-3;
    for (int k = skip ? start_[c + 1] : start_[c]; k < start_[c + 1]; ++k) {
      const int item = items_[k];
      if (item >= 0) {
        // A convex solid: its bounding box (slabs), then the intersection of its faces' half-spaces.
        const SolidRef& s = solid_refs_[item];
        double b0 = t_min, b1 = best;
        bool miss = false;
        for (int a = 0; a < 3 && !miss; ++a) {
          double ta = (s.lo[a] - o[a]) * inv_d[a], tb = (s.hi[a] - o[a]) * inv_d[a];
          if (ta > tb) std::swap(ta, tb);
          if (ta > b0) b0 = ta;
          if (tb < b1) b1 = tb;
          miss = b0 > b1;
        }
        if (miss) continue;
        double t_near = -std::numeric_limits<double>::max(), t_far = std::numeric_limits<double>::max();
        int near_plane = -1;
        for (int p = s.first_plane; p < s.first_plane + s.planes; ++p) {
          const Plane& pl = planes_[p];
          const double denom = pl.n.dot(d);
          const double num = pl.d - pl.n.dot(o);  // > 0: origin inside this half-space
          if (std::abs(denom) < 1e-12) {
            if (num < 0) {
              miss = true;
              break;
            }
            continue;
          }
          const double t = num / denom;
          if (denom < 0) {
            if (t > t_near) {
              t_near = t;
              near_plane = p;
            }
          } else if (t < t_far) {
            t_far = t;
          }
          if (t_near > t_far || t_far <= t_min) {
            miss = true;
            break;
          }
        }
        if (miss || near_plane < 0 || t_near <= t_min || t_near >= best || t_near > t_far) continue;
        best = t_near;
        best_face = &solids[item].faces[near_plane - s.first_plane];
      } else {
        // A ground triangle, seen from above only.
        const Triangle& tr = triangles_[~item];
        const double denom = tr.plane.n.dot(d);
        if (denom >= -1e-12) continue;
        const double t = (tr.plane.d - tr.plane.n.dot(o)) / denom;
        if (t <= t_min || t >= best) continue;
        const Eigen::Vector3d p = o + t * d;
        if (tr.edges[0].n.dot(p) < tr.edges[0].d - 1e-9 || tr.edges[1].n.dot(p) < tr.edges[1].d - 1e-9 ||
            tr.edges[2].n.dot(p) < tr.edges[2].d - 1e-9)
          continue;
        best = t;
        best_face = &ground[~item];
      }
    }
    const double t_exit = std::min(tx, ty);
    if (best_face != nullptr && best <= t_exit) break;
    if (t_exit > t1) break;
    t_enter = t_exit;
    if (tx < ty) {
      cx += sx;
      tx += dtx;
      if (cx < 0 || cx >= nx_) break;
    } else {
      cy += sy;
      ty += dty;
      if (cy < 0 || cy >= ny_) break;
    }
  }
  if (best_face == nullptr) return false;
  hit.t = best;
  hit.face = best_face;
  hit.point = o + best * d;
  return true;
}

float Scene::reflectance(const RayHit& hit) {
  const Material& m = hit.face->material;
  const Eigen::Vector2f uv = hit.face->uv(hit.point);
  const Texture* albedo = m.albedo_texture();
  float a = albedo ? albedo->sample(uv.x(), uv.y(), 0.0f) : 128.0f;
  if (m.detail) {
    const Eigen::Vector2f dv = hit.face->detail_uv(hit.point);
    a *= m.detail->sample(dv.x(), dv.y(), 0.0f) / 128.0f;
  }
  const float x = std::min(1.0f, a / 255.0f);
  return std::clamp(m.refl_a + m.refl_b * x * x, 0.0f, 1.0f);
}

namespace {

Face vertical_face(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double z0, double z1) {
  Face f;
  f.vertices = {Eigen::Vector3d(a.x(), a.y(), z0), Eigen::Vector3d(b.x(), b.y(), z0),
                Eigen::Vector3d(b.x(), b.y(), z1), Eigen::Vector3d(a.x(), a.y(), z1)};
  return f;
}

}  // namespace

Solid make_box(const Eigen::Vector3d& base, double heading, double length, double width, double height,
               const BoxFaces& bf) {
  const Eigen::Vector2d ex(std::cos(heading), std::sin(heading)), ey(-ex.y(), ex.x());
  const Eigen::Vector2d c = base.head<2>();
  const Eigen::Vector2d corners2[4] = {c - ex * length / 2 - ey * width / 2, c + ex * length / 2 - ey * width / 2,
                                       c + ex * length / 2 + ey * width / 2, c - ex * length / 2 + ey * width / 2};
  const double z0 = base.z(), z1 = base.z() + height;
  Solid s;
  double u_run = bf.side_u_offset;  // facade texture runs continuously around the building
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d a(corners2[i].x(), corners2[i].y(), 0), b(corners2[(i + 1) % 4].x(), corners2[(i + 1) % 4].y(), 0);
    Face f = vertical_face(a, b, z0, z1);
    const Eigen::Vector3d along = (b - a).normalized();
    f.tex_origin = Eigen::Vector3d(a.x(), a.y(), z0 + bf.side_v_top) - along * u_run;
    f.tex_u = along * bf.side_texels_per_m;
    f.tex_v = -Eigen::Vector3d::UnitZ() * bf.side_texels_per_m;
    if (bf.detail_texels_per_m > 0) {
      // Detail in (distance along the face from the world origin projected, height).
      f.detail_u = along * bf.detail_texels_per_m;
      f.detail_v = -Eigen::Vector3d::UnitZ() * bf.detail_texels_per_m;
    }
    f.material = bf.side;
    s.faces.push_back(f);
    u_run += (b - a).norm();
  }
  Face top, bottom;
  for (int i = 0; i < 4; ++i) top.vertices.emplace_back(corners2[i].x(), corners2[i].y(), z1);
  for (int i = 3; i >= 0; --i) bottom.vertices.emplace_back(corners2[i].x(), corners2[i].y(), z0);
  top.tex_u = Eigen::Vector3d::UnitX() * bf.top_texels_per_m;
  top.tex_v = Eigen::Vector3d::UnitY() * bf.top_texels_per_m;
  top.material = bf.top;
  bottom.material = bf.top;
  bottom.visible = false;
  s.faces.push_back(top);
  s.faces.push_back(bottom);
  s.finish();
  return s;
}

Solid make_prism(const Eigen::Vector3d& base, double radius, int sides, double height, const Material& m,
                 double texels_per_m) {
  Solid s;
  std::vector<Eigen::Vector3d> ring;
  for (int i = 0; i < sides; ++i) {
    const double a = 2 * M_PI * i / sides;
    ring.emplace_back(base.x() + radius * std::cos(a), base.y() + radius * std::sin(a), 0);
  }
  const double side_len = 2 * radius * std::sin(M_PI / sides);
  for (int i = 0; i < sides; ++i) {
    Face f = vertical_face(ring[i], ring[(i + 1) % sides], base.z(), base.z() + height);
    const Eigen::Vector3d along = (ring[(i + 1) % sides] - ring[i]).normalized();
    f.tex_origin = Eigen::Vector3d(ring[i].x(), ring[i].y(), base.z() + height) - along * (i * side_len);
    f.tex_u = along * texels_per_m;
    f.tex_v = -Eigen::Vector3d::UnitZ() * texels_per_m;
    f.material = m;
    s.faces.push_back(f);
  }
  Face top, bottom;
  for (int i = 0; i < sides; ++i) top.vertices.emplace_back(ring[i].x(), ring[i].y(), base.z() + height);
  for (int i = sides - 1; i >= 0; --i) bottom.vertices.emplace_back(ring[i].x(), ring[i].y(), base.z());
  top.tex_u = Eigen::Vector3d::UnitX() * texels_per_m;
  top.tex_v = Eigen::Vector3d::UnitY() * texels_per_m;
  top.material = m;
  bottom.material = m;
  bottom.visible = false;
  s.faces.push_back(top);
  s.faces.push_back(bottom);
  s.finish();
  return s;
}

Solid make_ellipsoid_crown(const Eigen::Vector3d& c, double rxy, double rz, const Material& m, double texels_per_m,
                           double twist) {
  // An icosahedron (convex, 20 faces), scaled and turned about z.
  const double p = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
                                    {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  const int tri[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                          {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                          {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  const double ca = std::cos(twist), sa = std::sin(twist);
  for (auto& q : v) {
    q.normalize();
    const double x = ca * q.x() - sa * q.y(), y = sa * q.x() + ca * q.y();
    q = Eigen::Vector3d(c.x() + rxy * x, c.y() + rxy * y, c.z() + rz * q.z());
  }
  Solid s;
  for (const auto& t : tri) {
    Face f;
    f.vertices = {v[t[0]], v[t[1]], v[t[2]]};
    // Outward orientation: flip if the Newell normal points to the centre.
    const Eigen::Vector3d n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
    if (n.dot(v[t[0]] - c) < 0) std::swap(f.vertices[1], f.vertices[2]);
    const Eigen::Vector3d nn = n.normalized();
    Eigen::Vector3d a = nn.unitOrthogonal(), b = nn.cross(a);
    f.tex_origin = c;
    f.tex_u = a * texels_per_m;
    f.tex_v = b * texels_per_m;
    f.material = m;
    s.faces.push_back(f);
  }
  s.finish();
  return s;
}

}  // namespace lvio::sim
