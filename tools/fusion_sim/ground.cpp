// The ground: 4 m tiles following the smoothed ground height under the route, textured near the street with a
// 128 x 128 raster per tile (3.1 cm texels: asphalt patches, lane markings, crossings, curbs, paving slabs) times
// a world-anchored asphalt grain, and a shared grass texture beyond.
#include <algorithm>
#include <cmath>
#include <memory>
#include <unordered_map>

#include "rng.hpp"
#include "town.hpp"

namespace lvio::sim {
namespace {

constexpr double kTile = 4.0;
constexpr int kTileTexels = 128;  // 32 texels/m
constexpr int kFieldStep = 4;     // street coordinates computed every 4 texels, interpolated between

std::uint64_t hash2(std::int64_t a, std::int64_t b, std::uint64_t seed) {
  return splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(a) * 0x9E3779B1u + static_cast<std::uint64_t>(b)));
}

// Grey level of grass at world x, y: beyond the street, and where a tile's street coordinates are unknown.
float grass_texel(double x, double y, const PeriodicNoise& grass) {
  return 95.0f + 35.0f * grass.at(static_cast<float>(x / 1.5), static_cast<float>(y / 1.5));
}

// Grey level of the street surface at lateral offset d and arc length a (world x, y for noise).
float street_texel(double d, double a, double x, double y, const StreetProfile& sp, const PeriodicNoise& patches,
                   const PeriodicNoise& grass, std::uint64_t seed) {
  const double wm = 0.06;  // half width of a marking
  if (d >= sp.road_right && d <= sp.road_left) {
    float v = 92.0f + 14.0f * patches.at(static_cast<float>(x / 3.0), static_cast<float>(y / 3.0));
    const bool edge = std::abs(d - (sp.road_right + 0.25)) < wm || std::abs(d - (sp.road_left - 0.25)) < wm;
    const bool dash = std::abs(d - sp.centre_line) < wm && std::fmod(a, 9.0) < 3.0;
    const double cw = std::fmod(a + 40.0, 160.0);  // a zebra crossing every 160 m
    const bool zebra = cw < 4.0 && std::fmod(d - sp.road_right + 10.0, 1.0) < 0.5 && d > sp.road_right + 0.4 &&
                       d < sp.road_left - 0.4;
    const double st = std::fmod(a + 44.5, 160.0);  // stop line before the crossing, in our lane
    const bool stop = st < 0.4 && d > sp.road_right + 0.4 && d < sp.centre_line;
    if (edge || dash || zebra || stop) v = 222.0f;
    return v;
  }
  const double curb = 0.15;
  if ((d > sp.road_left && d < sp.road_left + curb) || (d < sp.road_right && d > sp.road_right - curb)) return 172.0f;
  if ((d > sp.road_left && d < sp.road_left + sp.sidewalk) || (d < sp.road_right && d > sp.road_right - sp.sidewalk)) {
    const double slab = 0.4;
    const double fa = a / slab, fd = d / slab;
    const double ja = fa - std::floor(fa), jd = fd - std::floor(fd);
    if (ja < 0.04 || jd < 0.04) return 105.0f;  // joints
    const std::uint64_t h = hash2(static_cast<std::int64_t>(std::floor(fa)), static_cast<std::int64_t>(std::floor(fd)), seed);
    return 150.0f + 24.0f * (static_cast<float>(h >> 40) / static_cast<float>(1 << 24) - 0.5f);  // slab tone
  }
  return grass_texel(x, y, grass);
}

// What a street tile's raster depends on besides its corner: made once, shared by every tile's LazyTexture.
struct StreetPainter {
  const RouteIndex& route;
  StreetProfile street;
  PeriodicNoise patches, grass;
  std::uint64_t slab_seed;
  double street_half;

  // The 128 x 128 raster of the tile whose corner is (x0, y0): street coordinates on a coarse lattice, then texel
  // by texel.
  Texture paint(double x0, double y0) const {
    const int nf = kTileTexels / kFieldStep + 1;
    std::vector<double> fd(nf * nf), fa(nf * nf);
    std::vector<char> ok(nf * nf);
    for (int j = 0; j < nf; ++j)
      for (int i = 0; i < nf; ++i) {
        const Eigen::Vector2d q(x0 + i * kFieldStep * kTile / kTileTexels, y0 + j * kFieldStep * kTile / kTileTexels);
        const RouteIndex::Nearest n = route.nearest(q, street_half + 6.0, 1.0);
        ok[j * nf + i] = n.valid;
        fd[j * nf + i] = n.valid ? n.lateral : 1e3;
        fa[j * nf + i] = n.valid ? n.along : 0.0;
      }
    std::vector<std::uint8_t> tex(kTileTexels * kTileTexels);
    for (int v = 0; v < kTileTexels; ++v)
      for (int u = 0; u < kTileTexels; ++u) {
        const double gu = (u + 0.5) / kFieldStep, gv = (v + 0.5) / kFieldStep;
        const int i = std::min(nf - 2, static_cast<int>(gu)), j = std::min(nf - 2, static_cast<int>(gv));
        const double au = gu - i, av = gv - j;
        const int k00 = j * nf + i, k10 = k00 + 1, k01 = k00 + nf, k11 = k01 + 1;
        const double x = x0 + (u + 0.5) * kTile / kTileTexels, y = y0 + (v + 0.5) * kTile / kTileTexels;
        float val;
        if (ok[k00] && ok[k10] && ok[k01] && ok[k11]) {
          // Interpolate only when the four lattice points agree on the pass (no along-track jump).
          const double amax = std::max({fa[k00], fa[k10], fa[k01], fa[k11]});
          const double amin = std::min({fa[k00], fa[k10], fa[k01], fa[k11]});
          int kn = k00;
          if (au >= 0.5 && av < 0.5) kn = k10;
          if (au < 0.5 && av >= 0.5) kn = k01;
          if (au >= 0.5 && av >= 0.5) kn = k11;
          double d, a;
          if (amax - amin < 2.0) {
            d = (1 - av) * ((1 - au) * fd[k00] + au * fd[k10]) + av * ((1 - au) * fd[k01] + au * fd[k11]);
            a = (1 - av) * ((1 - au) * fa[k00] + au * fa[k10]) + av * ((1 - au) * fa[k01] + au * fa[k11]);
          } else {
            d = fd[kn];
            a = fa[kn];
          }
          val = street_texel(d, a, x, y, street, patches, grass, slab_seed);
        } else {
          val = grass_texel(x, y, grass);
        }
        tex[v * kTileTexels + u] = static_cast<std::uint8_t>(std::clamp(val, 0.0f, 255.0f) + 0.5f);
      }
    return Texture(kTileTexels, kTileTexels, std::move(tex), false);
  }
};

}  // namespace

void add_ground(World& w, const TownOptions& opt) {
  const RouteIndex& route = w.route;
  if (route.points().empty()) return;
  Rng rng(stream_seed(opt.seed, Stream::Scene, 77));
  const StreetProfile& sp = opt.street;
  PeriodicNoise patches(64, splitmix64(rng.engine()()));
  PeriodicNoise grass_noise(128, splitmix64(rng.engine()()));
  const std::uint64_t slab_seed = splitmix64(rng.engine()());
  const double street_half = std::max(-sp.road_right, sp.road_left) + sp.sidewalk + 0.5;
  const auto painter = std::make_shared<const StreetPainter>(
      StreetPainter{route, sp, std::move(patches), std::move(grass_noise), slab_seed, street_half});

  // Shared grass texture, world-mapped at 32 texels/m (16 m period).
  {
    const int N = 512;
    const std::vector<float> lo = fbm_texture(N, 16, 4, splitmix64(rng.engine()()));
    const std::vector<float> hi = fbm_texture(N, 128, 2, splitmix64(rng.engine()()));
    std::vector<std::uint8_t> t(N * N);
    for (int i = 0; i < N * N; ++i) t[i] = static_cast<std::uint8_t>(std::clamp(95.0f + 30.0f * lo[i] + 30.0f * hi[i], 0.0f, 255.0f));
    w.tile_textures.emplace_back(N, N, std::move(t), true);
  }
  const Texture* grass = &w.tile_textures.back();

  Eigen::Vector2d lo = route.points().front().position.head<2>(), hi = lo;
  for (const RoutePoint& p : route.points()) {
    lo = lo.cwiseMin(p.position.head<2>());
    hi = hi.cwiseMax(p.position.head<2>());
  }
  const double reach = opt.ground_reach;
  const int ix0 = static_cast<int>(std::floor((lo.x() - reach) / kTile)), ix1 = static_cast<int>(std::ceil((hi.x() + reach) / kTile));
  const int iy0 = static_cast<int>(std::floor((lo.y() - reach) / kTile)), iy1 = static_cast<int>(std::ceil((hi.y() + reach) / kTile));
  const int ncx = ix1 - ix0 + 1;
  std::unordered_map<std::int64_t, double> corner_z;
  auto corner = [&](int ix, int iy) {
    const std::int64_t key = static_cast<std::int64_t>(iy - iy0) * (ncx + 1) + (ix - ix0);
    auto it = corner_z.find(key);
    if (it != corner_z.end()) return it->second;
    const double z = route.ground_height({ix * kTile, iy * kTile});
    corner_z.emplace(key, z);
    return z;
  };
  const double half_diag = kTile * std::sqrt(0.5);
  for (int iy = iy0; iy < iy1; ++iy)
    for (int ix = ix0; ix < ix1; ++ix) {
      const Eigen::Vector2d c((ix + 0.5) * kTile, (iy + 0.5) * kTile);
      const RouteIndex::Nearest nc = route.nearest(c, reach + half_diag);
      if (!nc.valid) continue;
      const double x0 = ix * kTile, y0 = iy * kTile, x1 = x0 + kTile, y1 = y0 + kTile;
      const Eigen::Vector3d p00(x0, y0, corner(ix, iy)), p10(x1, y0, corner(ix + 1, iy)),
          p11(x1, y1, corner(ix + 1, iy + 1)), p01(x0, y1, corner(ix, iy + 1));
      const bool poor = in_spans(opt.texture_poor, nc.t - opt.sequence_start);
      Material m;
      m.refl_a = 0.05f;
      m.refl_b = 0.9f;
      Eigen::Vector3d tex_origin = Eigen::Vector3d::Zero(), tex_u = Eigen::Vector3d::UnitX() * 32.0,
                      tex_v = Eigen::Vector3d::UnitY() * 32.0;
      Eigen::Vector3d det_u = Eigen::Vector3d::UnitX() * 128.0, det_v = Eigen::Vector3d::UnitY() * 128.0;
      if (poor) {
        m.albedo = &w.lib.flat;
        m.detail = &w.lib.flat_detail;
      } else if (nc.distance < street_half + half_diag) {
        w.lazy_tile_textures.emplace_back([painter, x0, y0] { return painter->paint(x0, y0); });
        m.lazy_albedo = &w.lazy_tile_textures.back();
        m.detail = &w.lib.asphalt_detail;
        tex_origin = Eigen::Vector3d(x0, y0, 0);
        ++w.stats.textured_ground_tiles;
      } else {
        m.albedo = grass;
        m.detail = &w.lib.asphalt_detail;
      }
      for (int k = 0; k < 2; ++k) {
        Face f;
        f.vertices = k == 0 ? std::vector<Eigen::Vector3d>{p00, p10, p11} : std::vector<Eigen::Vector3d>{p00, p11, p01};
        f.tex_origin = tex_origin;
        f.tex_u = tex_u;
        f.tex_v = tex_v;
        f.detail_u = det_u;
        f.detail_v = det_v;
        f.material = m;
        f.finish();
        f.material.shade = face_shade(f.normal, w.sun);
        w.scene.ground.push_back(std::move(f));
      }
      ++w.stats.ground_tiles;
    }
}

}  // namespace lvio::sim
