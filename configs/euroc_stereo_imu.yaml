# Stereo + IMU on a EuRoC MAV sequence: unrectified 752x480 pairs with radial-tangential distortion at 20 Hz and
# the ADIS16448 IMU at 200 Hz, noise from sensor.yaml. Output in the IMU (body) frame, like EuRoC's ground truth.
#
#   fusion_host configs/euroc_stereo_imu.yaml --dataset .../V1_01_easy --output run
graph:
  window_size: 10
  anchor_first_keyframe: true
  function_tolerance: 1.0e-3    # a window re-solved at every keyframe needs no tighter stop (KITTI error unchanged, half the time)

sources:
  euroc:
    # path: the folder holding mav0/, given with --dataset

plugins:
  stereo: {}
  imu: {}
