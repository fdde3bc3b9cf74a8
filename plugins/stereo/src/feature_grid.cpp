#include "feature_grid.hpp"

#include <algorithm>

namespace lvio::stereo {

FeatureGrid make_feature_grid(KeyframeId keyframe, int rows, int cols, int width, int height,
                              const std::vector<FlowMatch>& matches) {
  FeatureGrid g;
  g.keyframe = keyframe;
  g.rows = rows;
  g.cols = cols;
  const auto n = static_cast<std::size_t>(rows * cols);
  g.count.assign(n, 0.f);
  g.mean_flow_x.assign(n, 0.f);
  g.mean_flow_y.assign(n, 0.f);
  for (const auto& m : matches) {
    const int c = std::clamp(static_cast<int>(m.now.x * static_cast<float>(cols) / static_cast<float>(width)), 0, cols - 1);
    const int r = std::clamp(static_cast<int>(m.now.y * static_cast<float>(rows) / static_cast<float>(height)), 0, rows - 1);
    const auto i = static_cast<std::size_t>(r * cols + c);
    g.count[i] += 1.f;
    g.mean_flow_x[i] += m.now.x - m.then.x;
    g.mean_flow_y[i] += m.now.y - m.then.y;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (g.count[i] > 0) {
      g.mean_flow_x[i] /= g.count[i];
      g.mean_flow_y[i] /= g.count[i];
    }
  }
  return g;
}

}  // namespace lvio::stereo
