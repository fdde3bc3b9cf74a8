# Lidar alone on a KITTI odometry sequence. Its scans carry no per-point time, so they are not deskewed; the
# motion model's constant-velocity prior ties consecutive keyframes. The body frame is the left camera (cam0), so
# the trajectory is in the frame of poses/NN.txt.
#
#   fusion_host configs/kitti_odometry_lidar.yaml --dataset .../dataset --set sources.kitti_odometry.sequence=05 \
#       --output run
graph:
  window_size: 10
  anchor_first_keyframe: true
  function_tolerance: 1.0e-3

sources:
  kitti_odometry:
    # path: the folder holding sequences/ and poses/, given with --dataset
    sequence: "00"

plugins:
  lidar:
    channels: {lidar: velodyne}
    create_keyframes: always
    keyframe_interval: 0.5     # s
    report_frames: true
    body_up: [0, -1, 0]        # cam0: y points down
  motion_model:
    channels: {clock: velodyne}
    create_keyframes: false
    report_frames: false
    nonholonomic: false        # its axes are a vehicle's (x forward, z up), not cam0's
