#pragma once
// Payloads that plugins publish for each other (PluginContext::publish), as CustomData with a fixed type name.
// They live in core so a producer and a consumer agree on the layout without linking each other.
#include <vector>

#include "lvio/keyframe_state.hpp"

namespace lvio {

// Per keyframe, the image split into rows × cols cells: how many features matched the previous keyframe, and
// their mean image motion (px). Row-major. The adaptive-weight agent reads it as its observation.
struct FeatureGrid {
  KeyframeId keyframe = 0;
  int rows = 0, cols = 0;
  std::vector<float> count, mean_flow_x, mean_flow_y;
};
inline constexpr const char* kFeatureGridType = "lvio.feature_grid";

}  // namespace lvio
