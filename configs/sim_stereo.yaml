# Stereo visual odometry on a simulated drive (fusion_sim's KITTI raw extract layout: rectified 1241x376 grey pairs
# at 10 Hz, exact calibration). The stereo plugin tracks, makes keyframes and adds reprojection factors; the core's
# sliding window solves them. The trajectory is the IMU (body) frame, like the simulator's ground truth.
#
#   fusion_sim --out sim --frames 1000
#   fusion_host configs/sim_stereo.yaml --dataset sim/2011_09_26/2011_09_26_drive_9001_extract --output run
#   fusion_eval sim/ground_truth.tum run/trajectory.tum --kitti
graph:
  window_size: 10              # keyframes free in the local bundle adjustment
  anchor_first_keyframe: true  # vision alone has no absolute frame: the world is the first keyframe's body frame
  function_tolerance: 1.0e-3    # a window re-solved at every keyframe needs no tighter stop (KITTI error unchanged, half the time)

sources:
  kitti_raw:
    # path: the drive folder, given with --dataset

plugins:
  stereo: {}
