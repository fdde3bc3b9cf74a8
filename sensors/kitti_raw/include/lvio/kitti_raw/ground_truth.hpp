#pragma once
// Ground truth of a drive: the OXTS pose of the IMU (body) frame at each camera frame, converted as the KITTI
// devkit's convertOxtsToPose does (see oxts_pose.hpp), with the first pose as the origin. Sync: the packet of the
// same index; extract: interpolated between the packets bracketing the camera stamp. Without cameras, one pose
// per OXTS packet at its own stamp.
#include <vector>

#include "lvio/diagnostics.hpp"
#include "lvio/kitti_raw/drive.hpp"
#include "lvio/source.hpp"

namespace lvio::kitti_raw {

// The longest packet gap (s) the extract layout interpolates across; frames in a longer gap get no pose.
inline constexpr double kMaxInterpolationGap = 0.1;

// `all_oxts` is the drive's OXTS before frame selection: its first packet sets the Mercator scale.
std::vector<StampedPose> compute_ground_truth(const Drive& selected, const OxtsFrames& all_oxts, Diagnostics& diag);

}  // namespace lvio::kitti_raw
