// Trajectory files: the input is a trajectory and a KITTI times.txt, cut by a "@@@@" line. The trajectory is read
// as TUM, KITTI (with and without the stamps) and EuRoC, by content, and as fusion_eval loads it. Accepted poses
// are rigid and finite, and fusion_eval's stamps strictly increase.

#include "fuzz_support.hpp"
#include "fusion_eval/inputs.hpp"
#include "lvio/trajectory_io.hpp"

namespace {

void check(const std::vector<lvio::StampedPose>& poses) {
  for (const lvio::StampedPose& p : poses) LVIO_FUZZ_CHECK(lvio::fuzz::is_rigid(p.pose));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = lvio::fuzz::split_input(data, size, 2);
  const auto& dir = lvio::fuzz::ScratchDir::get();
  const std::string path = dir.write("trajectory.txt", parts[0]);
  const std::string times = dir.write("times.txt", parts[1]);
  const std::vector<std::string> names{path, times};
  LVIO_FUZZ_EXPECT_NAMED(names, check(lvio::read_tum(path)));
  LVIO_FUZZ_EXPECT_NAMED(names, check(lvio::read_kitti(path)));
  LVIO_FUZZ_EXPECT_NAMED(names, check(lvio::read_kitti(path, lvio::read_times(times))));
  LVIO_FUZZ_EXPECT_NAMED(names, check(lvio::read_euroc(path)));
  LVIO_FUZZ_EXPECT_NAMED(names, check(lvio::read_trajectory(path)));
  for (const std::string& t : {std::string(), times}) {
    LVIO_FUZZ_EXPECT_NAMED(names, {
      const lvio::eval::Trajectory traj = lvio::eval::load_trajectory(path, t);
      check(traj.poses);
      for (std::size_t i = 1; i < traj.poses.size(); ++i)
        LVIO_FUZZ_CHECK(traj.poses[i].stamp > traj.poses[i - 1].stamp);
    });
  }
  return 0;
}
