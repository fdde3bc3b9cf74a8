# Lidar alone on a simulated drive: the lidar plugin registers every scan to its local map and makes a keyframe
# every keyframe_interval; the motion model's constant-velocity prior ties consecutive keyframes, which is all
# that holds the estimate along a direction the scan cannot see (a corridor). Output in the IMU (body) frame.
#
#   fusion_sim --out sim --frames 1000
#   fusion_host configs/sim_lidar.yaml --dataset sim/2011_09_26/2011_09_26_drive_9001_extract --output run
graph:
  window_size: 10              # keyframes free in the local solve
  anchor_first_keyframe: true  # the world is the first keyframe's body frame
  function_tolerance: 1.0e-3

sources:
  kitti_raw:
    # path: the drive folder, given with --dataset

plugins:
  lidar:
    channels: {lidar: velodyne}
    create_keyframes: always
    keyframe_interval: 0.5     # s
    report_frames: true        # one output pose per scan
  motion_model:
    channels: {clock: velodyne}
    create_keyframes: false    # the lidar makes them
    report_frames: false
