#include "fusion_eval/inputs.hpp"

#include <fmt/format.h>

#include "fusion_eval/association.hpp"
#include "fusion_eval/types.hpp"
#include "lvio/trajectory_io.hpp"

namespace lvio::eval {

Trajectory load_trajectory(const std::string& path, const std::string& times_path) {
  Trajectory t;
  t.path = path;
  try {
    t.format = detect_trajectory_format(path);
    if (!times_path.empty()) {
      if (t.format != TrajectoryFormat::Kitti)
        throw EvalError(fmt::format("{}: a times file ({}) applies to KITTI pose files only, this one is {}", path,
                                    times_path, trajectory_format_name(t.format)));
      t.poses = read_kitti(path, read_times(times_path));
    } else {
      t.poses = read_trajectory(path);
      t.has_stamps = t.format != TrajectoryFormat::Kitti;
    }
  } catch (const EvalError&) {
    throw;
  } catch (const std::exception& e) {
    throw EvalError(e.what());
  }
  if (t.poses.empty()) throw EvalError(path + ": no pose in the file");
  std::vector<StampedPose> kept;
  kept.reserve(t.poses.size());
  for (const StampedPose& p : t.poses)
    if (kept.empty() || p.stamp != kept.back().stamp) kept.push_back(p);
  t.duplicates_dropped = t.poses.size() - kept.size();
  t.poses = std::move(kept);
  const std::size_t bad = first_unordered_stamp(t.poses);
  if (bad != t.poses.size())
    throw EvalError(
        fmt::format("{}: time stamps must increase, but pose {} ({} s) does not come after pose {} "
                    "({} s)",
                    times_path.empty() ? path : times_path, bad + 1, format_stamp(t.poses[bad].stamp), bad,
                    format_stamp(t.poses[bad - 1].stamp)));
  return t;
}

}  // namespace lvio::eval
