# Stereo + lidar + IMU on a KITTI raw drive. Output in the IMU (body) frame, like the OXTS ground truth.
#
#   fusion_host configs/kitti_raw_stereo_lidar_imu.yaml --dataset .../2011_09_26/2011_09_26_drive_0013_sync --output run
include: kitti_raw_stereo_imu.yaml

plugins:
  stereo:
    keyframe_interval: 0.5     # s: with the lidar, denser keyframes pay (docs/benchmarks.md, issue 11)
    channels: {lidar: velodyne}
    lidar_depth: true          # new landmarks take their depth from the sweep (plugins/stereo/README.md)
    exposure: lidar_trigger    # KITTI's cameras fire as the Velodyne faces forward; images are stamped 17 ms later
  lidar:
    channels: {lidar: velodyne, idle_clock: stereo}
    create_keyframes: when_idle
    keyframe_interval: 0.5     # s: the camera silent this long, the lidar makes keyframes until it is back
