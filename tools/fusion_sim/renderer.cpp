#include "renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace lvio::sim {
namespace {

inline float fast_log2(float x) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return static_cast<float>(bits) * 1.1920928955078125e-7f - 126.94269504f;
}

Eigen::Vector4d sphere_of(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d c = 0.5 * (lo + hi);
  double r = 0;
  for (const auto& p : pts) r = std::max(r, (p - c).norm());
  return {c.x(), c.y(), c.z(), r};
}

}  // namespace

Renderer::Renderer(const World& world, int supersample) : world_(world), ss_(std::max(1, supersample)) {
  for (const Solid& s : world_.scene.solids) {
    std::vector<Eigen::Vector3d> pts = {s.lo, s.hi};
    solid_spheres_.push_back(sphere_of(pts));
  }
  for (const Face& f : world_.scene.ground) ground_spheres_.push_back(sphere_of(f.vertices));
}

float Renderer::depth_at(int x, int y) const {
  // The mean inverse depth of the pixel's samples, inverted.
  double s = 0;
  int n = 0;
  for (int j = 0; j < ss_; ++j)
    for (int i = 0; i < ss_; ++i) {
      const float d = depth_[static_cast<std::size_t>(y * ss_ + j) * w_ + (x * ss_ + i)];
      if (d > 0) {
        s += d;
        ++n;
      }
    }
  return n == ss_ * ss_ ? static_cast<float>(n / s) : 0.0f;
}

void Renderer::render(const Eigen::Isometry3d& camera_pose, const PinholeCamera& cam, std::vector<float>& out) {
  w_ = cam.width * ss_;
  h_ = cam.height * ss_;
  out_w_ = cam.width;
  fx_ = static_cast<float>(cam.fx * ss_);
  fy_ = static_cast<float>(cam.fy * ss_);
  // A low-resolution pixel centre x maps to supersampled coordinate s (x + 0.5) - 0.5.
  cx_ = static_cast<float>(ss_ * (cam.cx + 0.5) - 0.5);
  cy_ = static_cast<float>(ss_ * (cam.cy + 0.5) - 0.5);
  colour_.resize(static_cast<std::size_t>(w_) * h_);  // no clearing: every sample gets a face or the sky
  depth_.assign(static_cast<std::size_t>(w_) * h_, 0.0f);
  wrow_.resize(static_cast<std::size_t>(w_) * ss_);
  pass_.resize(static_cast<std::size_t>(w_) * ss_);

  const Eigen::Isometry3d cam_from_world = camera_pose.inverse();
  const Eigen::Vector3d centre = camera_pose.translation();
  // Frustum side planes in the camera frame (normals pointing inside), with a margin of a pixel.
  const double xl = (-0.5 - cam.cx) / cam.fx, xr = (cam.width - 0.5 - cam.cx) / cam.fx;
  const double yt = (-0.5 - cam.cy) / cam.fy, yb = (cam.height - 0.5 - cam.cy) / cam.fy;
  const Eigen::Vector3d planes[4] = {Eigen::Vector3d(1, 0, -xl).normalized(), Eigen::Vector3d(-1, 0, xr).normalized(),
                                     Eigen::Vector3d(0, 1, -yt).normalized(), Eigen::Vector3d(0, -1, yb).normalized()};
  auto visible = [&](const Eigen::Vector4d& s, float& dist) {
    const Eigen::Vector3d c = cam_from_world * Eigen::Vector3d(s.x(), s.y(), s.z());
    const double r = s.w();
    if (c.z() + r < kNear || c.z() - r > kFar) return false;
    for (const auto& p : planes)
      if (p.dot(c) < -r) return false;
    dist = static_cast<float>(c.norm() - r);
    return true;
  };
  // Front to back, so that the depth test rejects most hidden samples before shading.
  order_.clear();
  for (std::size_t i = 0; i < solid_spheres_.size(); ++i) {
    float d;
    if (visible(solid_spheres_[i], d)) order_.emplace_back(d, static_cast<int>(i));
  }
  for (std::size_t i = 0; i < ground_spheres_.size(); ++i) {
    float d;
    if (visible(ground_spheres_[i], d)) order_.emplace_back(d, ~static_cast<int>(i));
  }
  std::sort(order_.begin(), order_.end());
  for (const auto& [d, item] : order_) {
    if (item >= 0) {
      for (const Face& f : world_.scene.solids[item].faces)
        if (f.visible) draw_face(f, cam_from_world, centre);
    } else {
      draw_face(world_.scene.ground[~item], cam_from_world, centre);
    }
  }

  // Sky where nothing was drawn: brighter at the horizon. Then haze, then the box filter.
  const Eigen::Matrix3d R = camera_pose.linear();
  const float r20 = static_cast<float>(R(2, 0)), r21 = static_cast<float>(R(2, 1)), r22 = static_cast<float>(R(2, 2));
  for (int y = 0; y < h_; ++y) {
    const float ry = (y - cy_) / fy_;
    for (int x = 0; x < w_; ++x) {
      const std::size_t k = static_cast<std::size_t>(y) * w_ + x;
      if (depth_[k] > 0) continue;
      const float rx = (x - cx_) / fx_;
      const float elev = (r20 * rx + r21 * ry + r22) / std::sqrt(rx * rx + ry * ry + 1.0f);
      colour_[k] = 238.0f - 55.0f * std::clamp(elev * 2.0f, 0.0f, 1.0f);
    }
  }
  out.assign(static_cast<std::size_t>(cam.width) * cam.height, 0.0f);
  const float inv = 1.0f / static_cast<float>(ss_ * ss_);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      float s = 0;
      for (int j = 0; j < ss_; ++j) {
        const float* row = &colour_[static_cast<std::size_t>(y * ss_ + j) * w_ + x * ss_];
        for (int i = 0; i < ss_; ++i) s += row[i];
      }
      out[static_cast<std::size_t>(y) * cam.width + x] = s * inv;
    }
}

void Renderer::draw_face(const Face& f, const Eigen::Isometry3d& cam_from_world, const Eigen::Vector3d& centre) {
  if (f.normal.dot(centre) - f.offset <= 0) return;  // back face
  const Material& m = f.material;
  const Texture* albedo = m.albedo_texture();
  if (albedo == nullptr) return;
  Vertex poly[16];
  int n = 0;
  for (const auto& p : f.vertices) {
    if (n >= 8) break;
    const Eigen::Vector3d c = cam_from_world * p;
    const Eigen::Vector2f uv = f.uv(p);
    const Eigen::Vector2f dv = f.detail_uv(p);
    poly[n++] = {static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()),
                 uv.x(), uv.y(), dv.x(), dv.y()};
  }
  // Clip against the near plane, interpolating from the inside vertex so shared edges clip identically.
  Vertex clipped[16];
  int nc = 0;
  for (int i = 0; i < n; ++i) {
    const Vertex& a = poly[i];
    const Vertex& b = poly[(i + 1) % n];
    const bool ain = a.z >= kNear, bin = b.z >= kNear;
    if (ain) clipped[nc++] = a;
    if (ain != bin) {
      const Vertex& in = ain ? a : b;
      const Vertex& out = ain ? b : a;
      const float t = (kNear - in.z) / (out.z - in.z);
      Vertex v;
      v.x = in.x + t * (out.x - in.x);
      v.y = in.y + t * (out.y - in.y);
      v.z = kNear;
      v.u = in.u + t * (out.u - in.u);
      v.v = in.v + t * (out.v - in.v);
      v.du = in.du + t * (out.du - in.du);
      v.dv = in.dv + t * (out.dv - in.dv);
      clipped[nc++] = v;
    }
  }
  if (nc < 3) return;
  float bias = 0.0f;
  if (m.detail != nullptr) {
    const double a = f.tex_u.norm(), d = f.detail_u.norm();
    bias = (a > 0 && d > 0) ? static_cast<float>(std::log2(d / a)) : 0.0f;
  }
  // The supersampling factor as a compile-time constant, so that the per-pixel sample loops unroll.
  auto draw = [&](auto S) {
    for (int i = 1; i + 1 < nc; ++i) raster<decltype(S)::value>(clipped[0], clipped[i], clipped[i + 1], m, bias);
  };
  switch (ss_) {
    case 1: draw(std::integral_constant<int, 1>()); break;
    case 2: draw(std::integral_constant<int, 2>()); break;
    case 3: draw(std::integral_constant<int, 3>()); break;
    default: draw(std::integral_constant<int, 4>()); break;
  }
}

template <int S>
void Renderer::raster(const Vertex& a, const Vertex& b, const Vertex& c, const Material& m, float detail_bias) {
  // Project to supersampled pixels.
  struct P {
    float x, y, w, u, v, du, dv;  // w = 1/z, attributes divided by z
  };
  auto proj = [&](const Vertex& q) {
    const float iz = 1.0f / q.z;
    return P{fx_ * q.x * iz + cx_, fy_ * q.y * iz + cy_, iz, q.u * iz, q.v * iz, q.du * iz, q.dv * iz};
  };
  P p0 = proj(a), p1 = proj(b), p2 = proj(c);
  float area = (p1.x - p0.x) * (p2.y - p0.y) - (p1.y - p0.y) * (p2.x - p0.x);
  if (area == 0.0f || !std::isfinite(area)) return;
  if (area < 0) {
    std::swap(p1, p2);
    area = -area;
  }
  const float minx = std::min({p0.x, p1.x, p2.x}), maxx = std::max({p0.x, p1.x, p2.x});
  const float miny = std::min({p0.y, p1.y, p2.y}), maxy = std::max({p0.y, p1.y, p2.y});
  const int x0 = std::max(0, static_cast<int>(std::ceil(minx))), x1 = std::min(w_ - 1, static_cast<int>(std::floor(maxx)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(miny))), y1 = std::min(h_ - 1, static_cast<int>(std::floor(maxy)));
  if (x0 > x1 || y0 > y1) return;
  const float inv_area = 1.0f / area;
  // Screen-space gradients of the affine quantities (1/z and attributes over z).
  auto grad = [&](float q0, float q1, float q2, float& gx, float& gy) {
    gx = ((q1 - q0) * (p2.y - p0.y) - (q2 - q0) * (p1.y - p0.y)) * inv_area;
    gy = ((q2 - q0) * (p1.x - p0.x) - (q1 - q0) * (p2.x - p0.x)) * inv_area;
  };
  float wx, wy, ux, uy, vx, vy, dux_, duy_, dvx_, dvy_;
  grad(p0.w, p1.w, p2.w, wx, wy);
  grad(p0.u, p1.u, p2.u, ux, uy);
  grad(p0.v, p1.v, p2.v, vx, vy);
  grad(p0.du, p1.du, p2.du, dux_, duy_);
  grad(p0.dv, p1.dv, p2.dv, dvx_, dvy_);
  // Edges in a canonical vertex order (origin = the lexicographically smaller end): two triangles sharing an
  // edge compute bit-identical values of opposite sign, so with the inclusive test no sample falls in a crack.
  struct Edge {
    float ox, oy, dx, dy, sign;
  };
  auto make_edge = [](const P& q, const P& t) {
    const bool swap = (t.x < q.x) || (t.x == q.x && t.y < q.y);
    const P& o = swap ? t : q;
    const P& e = swap ? q : t;
    return Edge{o.x, o.y, e.x - o.x, e.y - o.y, swap ? -1.0f : 1.0f};
  };
  const Edge E[3] = {make_edge(p1, p2), make_edge(p2, p0), make_edge(p0, p1)};
  const P* V[3] = {&p0, &p1, &p2};
  const Texture& alb = *m.albedo_texture();
  const Texture* det = m.detail;
  const float shade = m.shade;
  const float inv_haze = 1.0f / kHazeDistance;
  // Multisampling: coverage and depth per sample (ss x ss per pixel), the texture shaded once per pixel and
  // triangle at the pixel centre, with the level of detail of the pixel's footprint.
  constexpr int s = S;
  const float centre = 0.5f * static_cast<float>(s - 1);
  const float lod_pixel = std::log2(static_cast<float>(s));
  auto span_of_row = [&](float fy, float& xs, float& xe) {
    xs = static_cast<float>(x0);
    xe = static_cast<float>(x1);
    for (int e = 0; e < 3; ++e) {
      const P& sv = *V[(e + 1) % 3];
      const P& tv = *V[(e + 2) % 3];
      // Inside: (t.x - s.x)(y - s.y) - (t.y - s.y)(x - s.x) >= 0, i.e. A (x - s.x) + R >= 0.
      const float A = -(tv.y - sv.y), R = (tv.x - sv.x) * (fy - sv.y);
      if (A > 0) {
        xs = std::max(xs, sv.x - R / A - 1.0f);
      } else if (A < 0) {
        xe = std::min(xe, sv.x - R / A + 1.0f);
      } else if (R < 0) {
        xe = -1.0f;
      }
    }
  };
  for (int by = y0 / s; by <= y1 / s; ++by) {
    float xs = 1e30f, xe = -1e30f;
    for (int j = 0; j < s; ++j) {
      const int y = by * s + j;
      if (y < y0 || y > y1) continue;
      float a0, a1;
      span_of_row(static_cast<float>(y), a0, a1);
      xs = std::min(xs, a0);
      xe = std::max(xe, a1);
    }
    const int xa = std::max(x0, static_cast<int>(std::floor(xs))), xb = std::min(x1, static_cast<int>(std::ceil(xe)));
    if (xa > xb) continue;
    // Coverage and depth of the span's samples, row by row in a branch-free loop the compiler vectorizes (the
    // same arithmetic per sample as a test per sample, so shared edges stay crack-free), then pixel by pixel.
    const int sx0 = xa / s * s, sx1 = xb / s * s + s - 1;
    bool row_ok[4];
    for (int j = 0; j < s; ++j) {
      const int y = by * s + j;
      row_ok[j] = y >= y0 && y <= y1;
      if (!row_ok[j]) continue;
      const float fy = static_cast<float>(y);
      const float row0 = E[0].dx * (fy - E[0].oy), row1 = E[1].dx * (fy - E[1].oy), row2 = E[2].dx * (fy - E[2].oy);
      const float wy_term = wy * (fy - p0.y);
      const float* zrow = &depth_[static_cast<std::size_t>(y) * w_];
      float* wr = &wrow_[static_cast<std::size_t>(j) * w_];
      std::uint8_t* pr = &pass_[static_cast<std::size_t>(j) * w_];
      for (int x = sx0; x <= sx1; ++x) {
        const float fx = static_cast<float>(x);
        const bool in0 = !(E[0].sign * (row0 - E[0].dy * (fx - E[0].ox)) < 0.0f);
        const bool in1 = !(E[1].sign * (row1 - E[1].dy * (fx - E[1].ox)) < 0.0f);
        const bool in2 = !(E[2].sign * (row2 - E[2].dy * (fx - E[2].ox)) < 0.0f);
        const float w = p0.w + wx * (fx - p0.x) + wy_term;
        wr[x] = w;
        pr[x] = static_cast<std::uint8_t>(in0 & in1 & in2 & !(w <= zrow[x]) & (x >= xa) & (x <= xb));
      }
    }
    for (int bx = xa / s; bx <= xb / s; ++bx) {
      int mask = 0;
      for (int j = 0; j < s; ++j)
        if (row_ok[j])
          for (int i = 0; i < s; ++i) mask |= pass_[static_cast<std::size_t>(j) * w_ + bx * s + i] << (j * s + i);
      if (mask == 0) continue;
      // Shade at the pixel centre (attributes extrapolate slightly for pixels on the triangle's edge).
      const float rx = bx * s + centre - p0.x, ry = by * s + centre - p0.y;
      const float w = std::max(p0.w + wx * rx + wy * ry, 1e-6f);
      const float iw = 1.0f / w;
      const float u = (p0.u + ux * rx + uy * ry) * iw;
      const float v = (p0.v + vx * rx + vy * ry) * iw;
      // d(u)/dx = (d(u/z)/dx - u d(1/z)/dx) z; the level of detail is the log2 of the larger footprint axis.
      const float dux = (ux - u * wx) * iw, dvx = (vx - v * wx) * iw;
      const float duy = (uy - u * wy) * iw, dvy = (vy - v * wy) * iw;
      const float fp = std::max(dux * dux + dvx * dvx, duy * duy + dvy * dvy);
      const float lod = 0.5f * fast_log2(fp + 1e-12f) + lod_pixel - 0.5f;
      float val = alb.sample(u, v, lod);
      if (det != nullptr) {
        const float du = (p0.du + dux_ * rx + duy_ * ry) * iw;
        const float dv = (p0.dv + dvx_ * rx + dvy_ * ry) * iw;
        val *= det->sample(du, dv, lod + detail_bias) * (1.0f / 128.0f);
      }
      val *= shade;
      // Haze h = z / (z + D).
      const float hz = iw * inv_haze;
      const float haze = hz / (1.0f + hz);
      const float colour = val + haze * (kHazeLevel - val);
      for (int j = 0; j < s; ++j)
        for (int i = 0; i < s; ++i)
          if (mask & (1 << (j * s + i))) {
            const std::size_t k = static_cast<std::size_t>(by * s + j) * w_ + (bx * s + i);
            depth_[k] = wrow_[static_cast<std::size_t>(j) * w_ + bx * s + i];
            colour_[k] = colour;
          }
    }
  }
}

}  // namespace lvio::sim
