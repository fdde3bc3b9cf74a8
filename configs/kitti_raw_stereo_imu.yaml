# Stereo + IMU on a KITTI raw drive. Made for the unsynced "extract" layout, whose OXTS IMU runs at 100 Hz; it also
# runs on the synced layout's 10 Hz OXTS, more coarsely. Output in the IMU (body) frame, like the OXTS ground truth.
#
#   fusion_host configs/kitti_raw_stereo_imu.yaml --dataset .../2011_09_26/2011_09_26_drive_0013_extract --output run
include: sim_stereo_imu.yaml

plugins:
  imu:
    # KITTI raw drives are short (drive_0013: 6 s): the IMU initializes over 4 keyframes (3 s of motion at the
    # stereo's 1 s keyframes) rather than 10. Denser keyframes, to reach 10 sooner, cost the stereo more than the
    # IMU gives (docs/benchmarks.md, issue 11).
    init_keyframes: 4
