#pragma once
// The agent's per-keyframe observation: the image cut into rows × cols cells, each holding how many features
// matched the previous keyframe and their mean image motion.
#include <opencv2/core.hpp>
#include <vector>

#include "lvio/observations.hpp"

namespace lvio::stereo {

struct FlowMatch {
  cv::Point2f now;   // left pixel at this keyframe
  cv::Point2f then;  // the same landmark's left pixel at the previous keyframe
};

FeatureGrid make_feature_grid(KeyframeId keyframe, int rows, int cols, int width, int height,
                              const std::vector<FlowMatch>& matches);

}  // namespace lvio::stereo
