# Lidar + IMU on a simulated drive: the lidar makes a keyframe every keyframe_interval from its scan-to-map
# registration; the IMU initializes over the first 10 of them, then deskews the sweeps and predicts each scan's
# pose, and its preintegration factors join the point-to-plane ones in the window. Output in the IMU (body) frame.
#
#   fusion_host configs/sim_lidar_imu.yaml --dataset sim/2011_09_26/2011_09_26_drive_9001_extract --output run
graph:
  window_size: 10
  anchor_first_keyframe: true
  function_tolerance: 1.0e-3

sources:
  kitti_raw:
    # path: the drive folder, given with --dataset

plugins:
  lidar:
    channels: {lidar: velodyne}
    create_keyframes: always
    keyframe_interval: 0.5     # s: the IMU initializes within 5 s
    report_frames: true
  imu: {}
