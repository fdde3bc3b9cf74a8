#pragma once
// Reads a trajectory file (TUM, KITTI or EuRoC, told apart by content like lvio::read_trajectory) and says
// whether its stamps are real: KITTI pose files carry none unless a times.txt is given.
#include <string>
#include <vector>

#include "lvio/source.hpp"
#include "lvio/trajectory_io.hpp"

namespace lvio::eval {

struct Trajectory {
  std::string path;
  TrajectoryFormat format = TrajectoryFormat::Tum;
  bool has_stamps = true;  // false: KITTI without times, pose i has stamp i s
  std::vector<StampedPose> poses;
  std::size_t duplicates_dropped = 0;  // poses with the stamp of the pose before them (the first is kept, as evo)
};

// times_path: a KITTI times.txt (one stamp in seconds per line) for a KITTI pose file; empty for none.
// Throws EvalError (with the file and line) on malformed content, no pose, or stamps that go back. A pose with
// exactly the stamp of the one before is dropped and counted (real files have them: TUM RGB-D's fr2/desk).
Trajectory load_trajectory(const std::string& path, const std::string& times_path = {});

}  // namespace lvio::eval
