# All three sensors on a simulated drive, in one window: the stereo plugin makes the keyframes and reports the
# frames; the lidar attaches the scan centred on each keyframe and adds point-to-plane factors next to the visual
# and IMU ones. When the camera goes blind the lidar makes keyframes itself after keyframe_interval.
#
#   fusion_host configs/sim_stereo_lidar_imu.yaml --dataset sim/2011_09_26/2011_09_26_drive_9001_extract --output run
include: sim_stereo_imu.yaml

plugins:
  stereo:
    channels: {lidar: velodyne}
    lidar_depth: true          # new landmarks take their depth from the sweep (plugins/stereo/README.md)
  lidar:
    channels: {lidar: velodyne, idle_clock: stereo}
    create_keyframes: when_idle
    keyframe_interval: 0.5     # s: the camera silent this long, the lidar makes keyframes until it is back
