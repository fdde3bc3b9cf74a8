// Poses held relative to a keyframe (lvio/pose_history.hpp): they follow the keyframe's corrections, keep the
// last pose seen when it is gone, and give a constant-velocity prediction from the last two.
#include <gtest/gtest.h>

#include "lvio/pose_history.hpp"

namespace {
using namespace lvio;

Eigen::Isometry3d pose(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0);
  return T;
}

KeyframeId add_keyframe(FactorGraph& g, const Eigen::Isometry3d& T, Timestamp stamp) {
  KeyframeState s;
  s.stamp = stamp;
  s.set_pose(T);
  Transaction tx = g.transaction();
  const KeyframeId id = tx.add_keyframe(s);
  g.apply(tx);
  return id;
}

TEST(KeyframeRelativePose, FollowsItsKeyframeAndKeepsTheLastPoseSeenWithoutIt) {
  FactorGraph g;
  const KeyframeId kf = add_keyframe(g, pose(10, 0, 0), 0);
  KeyframeRelativePose p(pose(12, 1, 0.1), g.latest_keyframe());
  const Eigen::Isometry3d C = pose(0, 5, 0.3);  // a correction of the keyframe
  g.correct_keyframes({{kf, C * pose(10, 0, 0)}});
  EXPECT_TRUE(p.follow(g));
  EXPECT_TRUE(p.pose().isApprox(C * pose(12, 1, 0.1), 1e-12));
  KeyframeRelativePose lost(pose(1, 2, 0), kf + 99, pose(0, 0, 0));
  EXPECT_FALSE(lost.follow(g));
  EXPECT_TRUE(lost.pose().isApprox(pose(1, 2, 0), 1e-12));
  KeyframeRelativePose world(pose(3, 4, 0), std::nullopt);
  EXPECT_FALSE(world.follow(g));
  EXPECT_TRUE(world.pose().isApprox(pose(3, 4, 0), 1e-12));
}

TEST(PoseHistory, PredictsAtConstantVelocityAndKeepsTheMotionWhenReanchored) {
  PoseHistory h;
  EXPECT_FALSE(h.predict(0));
  h.remember(from_seconds(0.0), KeyframeRelativePose(pose(0, 0, 0), std::nullopt));
  EXPECT_TRUE(h.predict(from_seconds(1.0))->isApprox(pose(0, 0, 0)));  // one pose: it stands
  h.remember(from_seconds(0.1), KeyframeRelativePose(pose(1, 0, 0.1), std::nullopt));
  // Turning at 1 rad/s while moving 10 m/s along the body's x: 0.1 s on, the same motion again, in the body frame.
  EXPECT_TRUE(h.predict(from_seconds(0.2))->isApprox(pose(1, 0, 0.1) * pose(1, 0, 0.1), 1e-12));
  EXPECT_NEAR(h.velocity().x(), 10.0, 1e-9);
  // Both held relative to one keyframe, then the keyframe moves: the motion between them is unchanged.
  h.reanchor(7, pose(0.5, 0, 0));
  const Eigen::Isometry3d C = pose(2, -1, 0.4);
  GraphSnapshot snap;
  KeyframeState moved;
  moved.id = 7;
  moved.set_pose(C * pose(0.5, 0, 0));
  snap.keyframes[7] = moved;
  h.follow(snap);
  EXPECT_TRUE(h.last().pose.isApprox(C * pose(1, 0, 0.1), 1e-12));
  EXPECT_TRUE((h.previous().pose.inverse() * h.last().pose).isApprox(pose(1, 0, 0.1), 1e-12));
  // Time going back starts over.
  h.remember(from_seconds(0.05), KeyframeRelativePose(pose(9, 9, 0), std::nullopt));
  EXPECT_EQ(h.size(), 1u);
}

}  // namespace
