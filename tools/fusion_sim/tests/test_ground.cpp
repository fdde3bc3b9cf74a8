// The ground's street tiles are painted when first seen, and the same whenever that is.
#include <gtest/gtest.h>

#include "renderer.hpp"
#include "rig.hpp"
#include "town.hpp"
#include "trajectory.hpp"

namespace lvio::sim {
namespace {

struct Drive {
  Trajectory traj = Trajectory::builtin_loop(600.0, SmoothingOptions{});
  Rig rig = kitti_rig();
  std::unique_ptr<World> town() const {
    TownOptions o;
    o.seed = 3;
    return build_town(traj, rig, 0.0, 590.0, o);
  }
  std::vector<float> frame(const World& w, double t) const {
    Renderer r(w, 1);
    std::vector<float> out;
    r.render(traj.at(t).pose * rig.body_from_cam0(), rig.camera, out);
    return out;
  }
};

int made(const World& w) {
  int n = 0;
  for (const LazyTexture& t : w.lazy_tile_textures) n += t.made() ? 1 : 0;
  return n;
}

TEST(Ground, StreetTilesArePaintedWhenFirstSeen) {
  const Drive d;
  const auto w = d.town();
  const int tiles = static_cast<int>(w->lazy_tile_textures.size());
  ASSERT_GT(tiles, 500);  // laps repeat: a 605 m lap's streets
  EXPECT_EQ(made(*w), 0);
  d.frame(*w, 10.0);
  const int first = made(*w);
  EXPECT_GT(first, 10);
  EXPECT_LT(first, tiles / 2);
  d.frame(*w, 10.0);
  EXPECT_EQ(made(*w), first);  // painted once
}

TEST(Ground, AFrameIsTheSameWhicheverTilesWerePaintedBefore) {
  const Drive d;
  const auto fresh = d.town();
  const auto used = d.town();
  for (double t : {30.0, 95.0, 200.0}) d.frame(*used, t);
  EXPECT_EQ(d.frame(*fresh, 60.0), d.frame(*used, 60.0));
}

}  // namespace
}  // namespace lvio::sim
