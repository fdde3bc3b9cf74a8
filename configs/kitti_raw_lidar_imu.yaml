# Lidar + IMU on a KITTI raw drive (synced or extract layout; the synced layout's OXTS runs at 10 Hz). Output in the
# IMU (body) frame, like the OXTS ground truth.
#
#   fusion_host configs/kitti_raw_lidar_imu.yaml --dataset .../2011_09_26/2011_09_26_drive_0013_sync --output run
include: sim_lidar_imu.yaml

plugins:
  lidar:
    keyframe_interval: 0.4     # s: the IMU initializes over 10 keyframes, here within 4 s of a short drive
