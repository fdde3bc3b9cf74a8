#pragma once
// Grey 8-bit textures with a box-filtered mip chain, sampled bilinearly at a level of detail (area filtering
// across distance). Coordinates are in texels of level 0; `wrap` repeats (sizes are powers of two), otherwise
// coordinates clamp to the edge.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <mutex>
#include <vector>

namespace lvio::sim {

class Texture {
 public:
  Texture() = default;
  // width and height must be powers of two when wrap is set.
  Texture(int width, int height, std::vector<std::uint8_t> texels, bool wrap);

  int width() const { return w_; }
  int height() const { return h_; }
  bool wrap() const { return wrap_; }
  int levels() const { return static_cast<int>(mips_.size()); }
  const std::vector<std::uint8_t>& level(int l) const { return mips_[l]; }

  // std::floor without SSE4.1 is a libm call; this is the same value for |x| < 2^22, where floats are exact
  // halves or coarser, and falls back to std::floor elsewhere (and for NaN).
  static inline float floor_of(float x) {
    if (!(std::abs(x) < 4194304.0f)) return std::floor(x);
    const float t = static_cast<float>(static_cast<int>(x));
    return t > x ? t - 1.0f : t;
  }

  // Bilinear at the nearest mip level to `lod` (log2 of texels per sample).
  inline float sample(float u, float v, float lod) const {
    int l = lod <= 0.f ? 0 : static_cast<int>(lod + 0.5f);
    if (l >= levels()) l = levels() - 1;
    const float inv = kInvPow2[l];  // = 1 / 2^l, exactly
    const int w = std::max(1, w_ >> l), h = std::max(1, h_ >> l);
    float x = u * inv - 0.5f, y = v * inv - 0.5f;
    const float fx0 = floor_of(x), fy0 = floor_of(y);
    const float ax = x - fx0, ay = y - fy0;
    int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0), x1, y1;
    if (wrap_) {
      x0 &= (w - 1);
      y0 &= (h - 1);
      x1 = (x0 + 1) & (w - 1);
      y1 = (y0 + 1) & (h - 1);
    } else {
      x1 = x0 + 1;
      y1 = y0 + 1;
      x0 = x0 < 0 ? 0 : (x0 >= w ? w - 1 : x0);
      x1 = x1 < 0 ? 0 : (x1 >= w ? w - 1 : x1);
      y0 = y0 < 0 ? 0 : (y0 >= h ? h - 1 : y0);
      y1 = y1 < 0 ? 0 : (y1 >= h ? h - 1 : y1);
    }
    const std::uint8_t* d = mips_[l].data();
    const float t00 = d[y0 * w + x0], t10 = d[y0 * w + x1], t01 = d[y1 * w + x0], t11 = d[y1 * w + x1];
    const float top = t00 + ax * (t10 - t00), bot = t01 + ax * (t11 - t01);
    return top + ay * (bot - top);
  }

 private:
  static constexpr float kInvPow2[16] = {1.f, 1.f / 2, 1.f / 4, 1.f / 8, 1.f / 16, 1.f / 32, 1.f / 64,
                                         1.f / 128, 1.f / 256, 1.f / 512, 1.f / 1024, 1.f / 2048, 1.f / 4096,
                                         1.f / 8192, 1.f / 16384, 1.f / 32768};
  int w_ = 0, h_ = 0;
  bool wrap_ = false;
  std::vector<std::vector<std::uint8_t>> mips_;
};

// A texture made on first use, once, by whichever thread asks first. A long drive's ground has tens of thousands of
// street tiles, each with its own raster, and a frame sees a few hundred: making them all before the first frame
// took most of the start of an hour's drive. `make` must depend on nothing that changes, so that the texels are the
// same whenever it runs.
class LazyTexture {
 public:
  explicit LazyTexture(std::function<Texture()> make) : make_(std::move(make)) {}
  LazyTexture(const LazyTexture&) = delete;
  LazyTexture& operator=(const LazyTexture&) = delete;
  const Texture& get() const {
    std::call_once(once_, [this] {
      texture_ = make_();
      make_ = nullptr;
      made_ = true;
    });
    return texture_;
  }
  bool made() const { return made_; }

 private:
  mutable std::once_flag once_;
  mutable std::atomic<bool> made_{false};
  mutable std::function<Texture()> make_;
  mutable Texture texture_;
};

}  // namespace lvio::sim
