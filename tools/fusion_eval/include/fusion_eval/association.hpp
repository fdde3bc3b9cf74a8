#pragma once
// Pairs the poses of the ground truth with those of the estimate, by time stamp (evo's
// sync.associate_trajectories) or, for two KITTI files without stamps, by index (the KITTI devkit).
#include <cstddef>
#include <string>
#include <vector>

#include "fusion_eval/types.hpp"
#include "lvio/source.hpp"

namespace lvio::eval {

struct Association {
  enum class Method { Timestamp, Index };
  Method method = Method::Timestamp;
  Timestamp max_diff = 0;       // accepted |t_gt - t_est|, for Method::Timestamp
  std::vector<std::size_t> gt;  // gt[k] and est[k] are the k-th matched pair, in increasing order
  std::vector<std::size_t> est;
  std::size_t size() const { return gt.size(); }
};

// evo's rule: the trajectory with fewer poses (the estimate when both have as many) drives; for each of its stamps
// the nearest stamp of the other (the first one on a tie) is taken when |difference| <= max_diff. evo can then use
// one pose of the other trajectory twice; here such a pose is kept only in its closest pair (the earlier one on a
// tie), so the association is one-to-one. Stamps must be strictly increasing in both.
Association associate_by_stamp(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est,
                               Timestamp max_diff);

// Pose i with pose i; both sequences must be equally long (as the KITTI devkit requires).
Association associate_by_index(std::size_t gt_size, std::size_t est_size);

// The first index at which stamps do not strictly increase, or poses.size() when they all do.
std::size_t first_unordered_stamp(const std::vector<StampedPose>& poses);

}  // namespace lvio::eval
