// The IMU's pose prediction for other plugins: from the newest base keyframe at or before the stamp asked for, so
// a lidar deskewing the sweep that ends at a new keyframe still gets the 0.1 s before it once the predictor has
// moved its base to that keyframe.
#include <gtest/gtest.h>

#include "lvio/factor_graph.hpp"
#include "pose_predictor.hpp"

namespace {
using namespace lvio;
using namespace lvio::imu;

constexpr double kG = 9.81;
constexpr double kSpeed = 10.0;  // m/s along x, level: the accelerometer reads +g up

TEST(PosePredictor, PredictsFromTheNewestBaseAtOrBeforeTheStamp) {
  FactorGraph graph;
  Transaction tx = graph.transaction();
  const VariableId down = tx.add_variable("gravity", {0, 0, -1});
  std::vector<KeyframeId> kf;
  for (int k = 0; k < 4; ++k) {
    KeyframeState s;
    s.stamp = from_seconds(0.1 * k);
    s.position = Eigen::Vector3d(kSpeed * 0.1 * k, 0, 0);
    s.velocity = Eigen::Vector3d(kSpeed, 0, 0);
    kf.push_back(tx.add_keyframe(s));
  }
  graph.apply(tx);
  PosePredictor predictor(graph, down, kG, from_seconds(0.02));
  for (int i = 0; i <= 40; ++i)
    predictor.add_sample({from_seconds(0.01 * i), Eigen::Vector3d(0, 0, kG), Eigen::Vector3d::Zero()});
  for (int k = 0; k < 4; ++k) predictor.rebase(kf[k], from_seconds(0.1 * k));
  // The base is now the keyframe at 0.3 s; the two before it still serve earlier stamps, the first no more.
  for (double t : {0.15, 0.25, 0.3, 0.35}) {
    const auto p = predictor.predict(from_seconds(t));
    ASSERT_TRUE(p) << "t = " << t;
    EXPECT_NEAR(p->translation().x(), kSpeed * t, 1e-9) << "t = " << t;
    EXPECT_NEAR(p->translation().z(), 0, 1e-9) << "t = " << t;
  }
  EXPECT_FALSE(predictor.predict(from_seconds(0.05)));  // before the oldest base kept
  EXPECT_FALSE(predictor.predict(from_seconds(0.45)));  // further than max_extrapolation past the last sample
}

}  // namespace
