# Stereo + IMU on a KITTI raw drive. Made for the unsynced "extract" layout, whose OXTS IMU runs at 100 Hz; it also
# runs on the synced layout's 10 Hz OXTS, more coarsely. Output in the IMU (body) frame, like the OXTS ground truth.
#
#   fusion_host configs/kitti_raw_stereo_imu.yaml --dataset .../2011_09_26/2011_09_26_drive_0013_extract --output run
include: sim_stereo_imu.yaml

plugins:
  stereo:
    keyframe_interval: 0.5  # s: KITTI raw drives are short; the IMU initializes over 10 keyframes, here within 5 s
