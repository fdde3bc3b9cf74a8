# Stereo + lidar + IMU on a KITTI raw drive. Output in the IMU (body) frame, like the OXTS ground truth.
#
#   fusion_host configs/kitti_raw_stereo_lidar_imu.yaml --dataset .../2011_09_26/2011_09_26_drive_0013_sync --output run
include: kitti_raw_stereo_imu.yaml

plugins:
  lidar:
    channels: {lidar: velodyne}
    create_keyframes: when_idle
    keyframe_interval: 1.0     # s: longer than the stereo plugin's 0.5 s here
