# GPS + vehicle motion model on a simulated drive (fusion_sim's KITTI raw extract layout). The gps plugin takes the
# simulated receiver (gps/, 10 Hz, 1 m noise, a drifting bias and multipath outliers); motion_model makes one
# keyframe per camera frame and ties them with constant-velocity, attitude and no-side-slip factors. The camera
# images are not used yet: the stereo and IMU plugins join this config as they land.
#
#   fusion_sim --out sim
#   fusion_host configs/sim_gps.yaml --dataset sim/2011_09_26/2011_09_26_drive_9001_extract --output run
#   fusion_eval sim/ground_truth.tum run/trajectory.tum --plot run/trajectory.png
graph:
  window_size: 30              # keyframes (3 s at 10 Hz): several GPS fixes per window
  anchor_first_keyframe: false # GPS fixes the world frame: it is local ENU at the first fix
  old_keyframes: marginalize   # held fixed, keyframes that left with a wrong position hold the window there

sources:
  kitti_raw:
    # path: the drive folder, given with --dataset
    gps_from: auto             # the receiver in gps/ (fusion_sim writes one), not the OXTS ground truth

plugins:
  motion_model:
    channels: {clock: stereo}  # a keyframe and an output pose per camera frame
    keyframe_interval: 0.1     # s
  gps:
    channels: {gnss: gps}
