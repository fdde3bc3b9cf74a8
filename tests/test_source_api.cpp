// A data source compiles against lvio/source.hpp alone: none of the sources' headers may pull in the factor graph
// or Ceres, so this file does not build if one does.
#include <gtest/gtest.h>

#include "lvio/euroc/euroc_source.hpp"
#include "lvio/kitti_odometry/kitti_odometry_source.hpp"
#include "lvio/kitti_raw/kitti_raw_source.hpp"
#include "lvio/source.hpp"

#if defined(CERES_PUBLIC_TYPES_H_) || defined(CERES_PUBLIC_COST_FUNCTION_H_) || defined(CERES_PUBLIC_MANIFOLD_H_) || \
    defined(CERES_PUBLIC_PROBLEM_H_)
#error "a source header includes Ceres: sources must compile against lvio/source.hpp alone"
#endif
#ifdef LVIO_FACTOR_GRAPH_HPP_INCLUDED
#error "a source header includes the factor graph"
#endif

TEST(SourceApi, SourcesDescribeThemselvesWithoutTheFactorGraph) {
  for (const lvio::PluginSpec& spec :
       {lvio::euroc::EurocSource::spec(), lvio::kitti_odometry::KittiOdometrySource::spec(),
        lvio::kitti_raw::KittiRawSource::spec()}) {
    EXPECT_FALSE(spec.channels.empty());
    EXPECT_FALSE(spec.description.empty());
  }
}
