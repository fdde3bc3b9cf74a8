#include <gtest/gtest.h>

#include "feature_grid.hpp"

namespace lvio::stereo {
namespace {

TEST(FeatureGrid, CountsAndMeanFlowPerCellRowMajor) {
  // 1200×400 image in 4×12 cells of 100×100 px.
  const std::vector<FlowMatch> m = {{{50, 50}, {40, 50}},      // cell (0, 0), flow (10, 0)
                                    {{60, 70}, {60, 90}},      // cell (0, 0), flow (0, -20)
                                    {{1199, 399}, {1190, 395}},  // last cell, flow (9, 4)
                                    {{250, 150}, {260, 150}}};   // cell (1, 2), flow (-10, 0)
  const FeatureGrid g = make_feature_grid(7, 4, 12, 1200, 400, m);
  EXPECT_EQ(g.keyframe, 7u);
  ASSERT_EQ(g.count.size(), 48u);
  EXPECT_EQ(g.count[0], 2.f);
  EXPECT_FLOAT_EQ(g.mean_flow_x[0], 5.f);
  EXPECT_FLOAT_EQ(g.mean_flow_y[0], -10.f);
  EXPECT_EQ(g.count[47], 1.f);
  EXPECT_FLOAT_EQ(g.mean_flow_y[47], 4.f);
  EXPECT_EQ(g.count[12 + 2], 1.f);
  EXPECT_FLOAT_EQ(g.mean_flow_x[14], -10.f);
  float total = 0;
  for (float c : g.count) total += c;
  EXPECT_EQ(total, 4.f);
}

}  // namespace
}  // namespace lvio::stereo
